# A sharded `gaitmap generate` as a Kubernetes Indexed Job: the pod of index i computes shard i
# (`--shard auto/N` reads JOB_COMPLETION_INDEX, which Kubernetes sets) into
# /work/parts/part-i.gmap on the shared volume. Keep `completions` and the N of `--shard
# auto/N` equal. A retried index continues from its journal (`--resume`).
#   kubectl apply -f pvc.yaml -f generate-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/gaitmap-generate
#   kubectl apply -f merge-job.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: gaitmap-generate
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 3
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: generate
          # Any image with gaitmap on its PATH; deploy/k8s/Dockerfile builds one.
          image: gaitmap:latest
          command: ["sh", "-c"]
          args:
            - >-
              mkdir -p /work/parts &&
              exec gaitmap generate --contacts /work/input/contacts.csv --fingers 3 --mu 0.3 --radius 7
              --shard auto/8 --resume -o /work/parts/part-$JOB_COMPLETION_INDEX.gmap
          resources:
            requests:
              cpu: "2"
              memory: 256Mi
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: gaitmap-work
