# The merge of the sweep in sweep-job.yaml, applied once that Job is complete (run.sh):
# the table of the whole sweep in the pod's log, the plot in /out/reuse.png. Like
# `table reuse`, it exits 1 when not every run succeeded.
apiVersion: batch/v1
kind: Job
metadata:
  name: taskmap-reuse-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: taskmap:latest
          command: [/taskmap/target/release/taskmap]
          args: [merge, /out, --plot, /out/reuse.png]
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: taskmap-sweep
