# A Kubernetes Indexed Job: pod i runs shard i of `objrecon batch` (JOB_COMPLETION_INDEX).
#   kubectl apply -f deploy/kubernetes/objrecon-job.yaml
#   kubectl wait --for=condition=complete job/objrecon-ycbv --timeout=24h
#   kubectl apply -f deploy/kubernetes/objrecon-merge.yaml
# Set the image (built from deploy/Dockerfile and pushed to your registry), the two volumes
# (the recordings, read-only; the results, shared ReadWriteMany) and keep SHARDS equal to
# completions. A failed pod is retried; finished sequences are skipped on the retry.
apiVersion: batch/v1
kind: Job
metadata:
  name: objrecon-ycbv
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimit: 32
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: objrecon
          image: registry.example.org/objrecon:0.1.0
          env:
            - name: SHARDS
              value: "16"
          command: ["/bin/sh", "-c"]
          args:
            - exec objrecon batch --list /data/sequences.txt --shard "${JOB_COMPLETION_INDEX}/${SHARDS}"
              --out /results --threads 2
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {cpu: "2", memory: 2Gi}
          volumeMounts:
            - {name: data, mountPath: /data, readOnly: true}
            - {name: results, mountPath: /results}
      securityContext:
        runAsUser: 1000
        fsGroup: 1000
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: ycbv-data, readOnly: true}
        - name: results
          persistentVolumeClaim: {claimName: objrecon-results}
