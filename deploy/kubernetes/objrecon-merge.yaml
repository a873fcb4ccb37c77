# After objrecon-ycbv has completed: merges its shards into /results/batch-report.{md,json}
# (fails, and says why, if a sequence is missing or was done twice).
#   kubectl apply -f deploy/kubernetes/objrecon-merge.yaml && kubectl logs -f job/objrecon-ycbv-merge
apiVersion: batch/v1
kind: Job
metadata:
  name: objrecon-ycbv-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.org/objrecon:0.1.0
          args: ["eval", "--merge", "/results"]
          resources:
            requests: {cpu: "1", memory: 1Gi}
            limits: {cpu: "1", memory: 1Gi}
          volumeMounts:
            - {name: results, mountPath: /results}
      securityContext:
        runAsUser: 1000
        fsGroup: 1000
      volumes:
        - name: results
          persistentVolumeClaim: {claimName: objrecon-results}
