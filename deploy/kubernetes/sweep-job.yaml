# A retarder sweep as a Kubernetes Indexed Job: pod i (JOB_COMPLETION_INDEX, 0-based) runs
# slice i+1 of 8 into /data/shards/i+1 on a shared volume; kubernetes/merge-job.yaml joins them
# (docs/cluster.md). The image holds the retarder binary and the scenario (kubernetes/Dockerfile).
apiVersion: batch/v1
kind: Job
metadata:
  name: retarder-sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: retarder:latest
          env:
            - name: SHARDS
              value: "8"
          command:
            - sh
            - -c
            - >-
              retarder sweep /scenarios/brake-step.toml
              --vary valve.spring_rate_n_m=50:500:10
              --vary valve.port_shape=circular,rectangular
              --shard $((JOB_COMPLETION_INDEX + 1))/$SHARDS
              --out /data/shards/$((JOB_COMPLETION_INDEX + 1)) --quiet
          resources:
            requests:
              cpu: "2"
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: retarder-data
