# The shared volume of the sharded run: the contact set in /work/input, the parts in
# /work/parts, the merged file in /work. Every pod of both Jobs mounts it, possibly on
# different nodes at once, hence ReadWriteMany (NFS, CephFS, a cloud file store).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: gaitmap-work
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 20Gi
