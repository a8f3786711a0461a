# A campaign on Kubernetes: an Indexed Job whose pods each run one deterministic shard of the campaign
# (`jetsim campaign --shard I/N`, I = JOB_COMPLETION_INDEX, N = completions) with the project image
# (docker/Dockerfile), writing to a shared volume; then merge the shards and aggregate them once:
#   jetsim campaign --merge /campaign/shard-0 ... /campaign/shard-<N-1> --out /campaign/merged
# See docs/campaign.md. Set `completions` and JETSIM_SHARDS to the same N, and point the image at your
# registry's copy of the project image (built with: docker build -f docker/Dockerfile -t jetsim .).
apiVersion: batch/v1
kind: Job
metadata:
  name: jetsim-campaign-icra2023
  labels:
    app.kubernetes.io/name: jetsim-campaign
spec:
  completionMode: Indexed
  completions: 4          # N shards
  parallelism: 4          # pods at a time
  backoffLimitPerIndex: 2 # a failed pod is retried; a retried shard resumes its completed runs
  maxFailedIndexes: 4
  template:
    metadata:
      labels:
        app.kubernetes.io/name: jetsim-campaign
    spec:
      restartPolicy: Never
      containers:
        - name: campaign
          image: jetsim:latest
          imagePullPolicy: IfNotPresent
          workingDir: /src
          env:
            - name: JETSIM_SHARDS
              value: "4"  # = completions
            - name: JETSIM_CAMPAIGN
              value: scenarios/campaigns/icra2023.json
            - name: JETSIM_JOBS
              value: "2"  # worker threads per pod (= the CPU request)
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec ./build/jetsim campaign "$JETSIM_CAMPAIGN"
              --shard "${JOB_COMPLETION_INDEX}/${JETSIM_SHARDS}"
              --jobs "$JETSIM_JOBS" --no-report
              --out "/campaign/shard-${JOB_COMPLETION_INDEX}"
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: results
              mountPath: /campaign
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: jetsim-campaign-results  # ReadWriteMany, shared by the shards and the merge step
