# The last step of oodwatch-batch.yaml: once every shard has completed, one
# `oodwatch batch --resume` over the shared folder writes summary.csv,
# summary.md, runs.csv and the sweep figures (it runs nothing again).
apiVersion: batch/v1
kind: Job
metadata:
  name: oodwatch-batch-summary
  labels:
    step: summary
spec:
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: summary
          image: oodwatch:latest
          args: ["batch", "/batch/batch.toml", "--out", "/out/batch", "--resume", "-q"]
          volumeMounts:
            - { name: batch, mountPath: /batch, readOnly: true }
            - { name: out, mountPath: /out }
      volumes:
        - name: batch
          configMap: { name: oodwatch-batch }
        - name: out
          persistentVolumeClaim: { claimName: oodwatch-out }
