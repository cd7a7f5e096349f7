# Joins the slices of kubernetes/sweep-job.yaml (apply it once that Job has completed):
#   kubectl wait --for=condition=complete job/retarder-sweep && kubectl apply -f merge-job.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: retarder-merge
spec:
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: retarder:latest
          command:
            - sh
            - -c
            - retarder merge /data/shards/* --out /data/sweep
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: retarder-data
