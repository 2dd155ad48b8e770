# An oodwatch batch as a Kubernetes Indexed Job: 4 shards, each a pod running
# `oodwatch batch --shard k8s/4` (its index from JOB_COMPLETION_INDEX), all
# writing into one ReadWriteMany volume; then the Job of
# oodwatch-batch-summary.yaml writes the summary.
#
#   kubectl create configmap oodwatch-batch --from-file=batch.toml
#   kubectl apply -f oodwatch-batch.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/oodwatch-batch
#   kubectl apply -f oodwatch-batch-summary.yaml
#
# The image is any that holds the oodwatch binary on its PATH (for example one
# built with `cargo install --path .` on a Debian base). Keep `completions`, the
# `k8s/N` of the arguments and `parallelism` in step.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: oodwatch-out
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 20Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: oodwatch-batch
  labels:
    step: shards
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  maxFailedIndexes: 4
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: oodwatch:latest
          args: ["batch", "/batch/batch.toml", "--out", "/out/batch",
                 "--shard", "k8s/4", "--jobs", "1", "-q"]
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - { name: batch, mountPath: /batch, readOnly: true }
            - { name: out, mountPath: /out }
      volumes:
        - name: batch
          configMap: { name: oodwatch-batch }
        - name: out
          persistentVolumeClaim: { claimName: oodwatch-out }
