# A sharded taskmap sweep as a Kubernetes Indexed Job: `completions` pods, each with its
# JOB_COMPLETION_INDEX (0 to completions - 1), each running that shard of `table reuse` and
# appending its lines to a volume they all share; merge-job.yaml then prints the table.
# run.sh applies both in order.
#
# The image holds this repository built in place at /taskmap (bash scripts/setup.sh;
# cargo build --release -p taskmap): the binary finds examples/ and sim/scenes/ where it was
# built. Set `image` to yours; keep --shards equal to completions.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: taskmap-sweep
spec:
  # Pods on different nodes write to it: a storage class that offers ReadWriteMany.
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: taskmap-reuse
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  # A failed pod is replaced by one with the same index, which runs only the items its
  # file does not hold yet.
  backoffLimit: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: taskmap:latest
          # Kubernetes expands $(JOB_COMPLETION_INDEX), which it sets in every pod of an
          # Indexed Job; taskmap also reads it from the environment, with --shards.
          command: [/taskmap/target/release/taskmap]
          args:
            - table
            - reuse
            - --seeds
            - "5"
            - --jobs
            - "4"
            - --shards
            - "4"
            - --lines
            - /out/shard-$(JOB_COMPLETION_INDEX).jsonl
          resources:
            requests:
              cpu: "4"
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: taskmap-sweep
