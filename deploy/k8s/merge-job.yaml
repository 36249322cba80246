# Joins the parts once every index of job/gaitmap-generate has completed (apply it after
# `kubectl wait --for=condition=complete job/gaitmap-generate`). The merged file is
# byte-identical to an unsharded `gaitmap generate`; merge refuses missing, duplicated or
# foreign parts.
apiVersion: batch/v1
kind: Job
metadata:
  name: gaitmap-merge
spec:
  completions: 1
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: gaitmap:latest
          command: ["sh", "-c"]
          args:
            - exec gaitmap merge /work/parts/part-*.gmap -o /work/maps.gmap
          resources:
            requests:
              cpu: "1"
              memory: 64Mi
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: gaitmap-work
