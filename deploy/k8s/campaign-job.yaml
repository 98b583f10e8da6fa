# SPDX-License-Identifier: GPL-3.0-or-later
# A `manhole campaign` as a Kubernetes Indexed Job: pod k runs shard k of `completions` (`--shard auto`
# reads JOB_COMPLETION_INDEX and MANHOLE_SHARD_COUNT) into /results/shard-<k> on a shared volume. When
# the Job has completed, merge with a second Job (or by hand):
#   manhole campaign merge /results/shard-* --out /results/merged
# Build an image with the installed `manhole` (cmake --install) and the ../shared calibration, and set
# `image` below; MANHOLE_SHARD_COUNT must equal `completions`.
apiVersion: batch/v1
kind: Job
metadata:
  name: manhole-campaign
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: campaign
          image: registry.example.org/manhole:0.1.0
          command: ["/bin/sh", "-c"]
          args:
            - >-
              manhole campaign --scenario builtin:straight --scenario builtin:right-angle
              --seeds 1-1000 --jobs 1 --shard auto --quiet
              --out /results/shard-${JOB_COMPLETION_INDEX}
          env:
            - name: MANHOLE_SHARD_COUNT
              value: "4"
          resources:
            requests: {cpu: "1", memory: "1Gi"}
          volumeMounts:
            - {name: results, mountPath: /results}
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: manhole-campaign-results
