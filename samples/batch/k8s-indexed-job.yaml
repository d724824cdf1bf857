# A Kubernetes Indexed Job: 8 pods, pod k bakes shard k of the manifest.
#   kubectl apply -f samples/batch/k8s-indexed-job.yaml
# Kubernetes sets JOB_COMPLETION_INDEX (0..completions-1) in every pod of an Indexed Job;
# texgraph's shards are 0-based, so it goes straight into --shard. The image holds
# texgraph and the repository's samples/ (at /texgraph); outputs and reports go to the
# volume mounted at /texgraph/samples/batch/out.
apiVersion: batch/v1
kind: Job
metadata:
  name: texgraph-variants
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: texgraph
          image: registry.example.com/texgraph:0.1.0
          workingDir: /texgraph
          command: ["/bin/sh", "-c"]
          args:
            - >-
              texgraph batch samples/batch/variants.json
              --shard "${JOB_COMPLETION_INDEX}/8" --threads 4 --quiet --skip-existing
              --report "samples/batch/out/report.${JOB_COMPLETION_INDEX}.json"
          resources:
            requests: {cpu: "4", memory: 4Gi}
            limits: {cpu: "4", memory: 4Gi}
          volumeMounts:
            - {name: out, mountPath: /texgraph/samples/batch/out}
      volumes:
        - name: out
          persistentVolumeClaim: {claimName: texgraph-out}
