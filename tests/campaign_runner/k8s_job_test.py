#!/usr/bin/env python3
"""The Kubernetes Indexed Job of docker/campaign-job.yaml, checked without a cluster.

What a cluster would do with the manifest is done here by hand: for every completion index I in
0..completions-1, the container's command runs in its working directory (the source tree) with the
container's environment plus JOB_COMPLETION_INDEX=I, and with the results volume's mount path mapped to a
temporary directory. The campaign is swapped for the reduced smoke campaign through the same environment
variable the manifest reads (JETSIM_CAMPAIGN). Then the shards are merged as docs/campaign.md says, and
the merged campaign must hold every run of the campaign exactly once, all complete. The manifest's own
consistency is checked too: an Indexed Job, JETSIM_SHARDS equal to completions, the results volume
mounted where the command writes.

Usage: k8s_job_test.py --jetsim BUILD/jetsim --root SOURCE_DIR
"""
import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile

import yaml


def fail(message):
    print("k8s_job_test: FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--jetsim", required=True)
    parser.add_argument("--root", required=True)
    parser.add_argument("--campaign", default="scenarios/campaigns/smoke.json")
    args = parser.parse_args()
    root = os.path.abspath(args.root)
    jetsim = os.path.abspath(args.jetsim)

    manifest_path = os.path.join(root, "docker", "campaign-job.yaml")
    with open(manifest_path) as f:
        job = yaml.safe_load(f)
    check(job.get("apiVersion") == "batch/v1" and job.get("kind") == "Job", "not a batch/v1 Job")
    spec = job["spec"]
    check(spec.get("completionMode") == "Indexed", "completionMode must be Indexed")
    completions = int(spec["completions"])
    check(completions >= 2, "completions must be at least 2 to shard anything")
    check(1 <= int(spec.get("parallelism", completions)) <= completions, "parallelism must be in [1, completions]")
    pod = spec["template"]["spec"]
    check(pod.get("restartPolicy") in ("Never", "OnFailure"), "a Job's pods need restartPolicy Never or OnFailure")
    (container,) = pod["containers"]
    env = {e["name"]: str(e["value"]) for e in container.get("env", [])}
    check(int(env.get("JETSIM_SHARDS", "-1")) == completions,
          "JETSIM_SHARDS (%s) must equal completions (%d)" % (env.get("JETSIM_SHARDS"), completions))
    check("JETSIM_CAMPAIGN" in env, "the manifest must name its campaign in JETSIM_CAMPAIGN")
    check(os.path.isfile(os.path.join(root, env["JETSIM_CAMPAIGN"])),
          "JETSIM_CAMPAIGN %s is not a file of the source tree" % env["JETSIM_CAMPAIGN"])
    mounts = {m["name"]: m["mountPath"] for m in container.get("volumeMounts", [])}
    volumes = {v["name"] for v in pod.get("volumes", [])}
    check(mounts and set(mounts) <= volumes, "every volume mount needs a volume")
    (mount_path,) = mounts.values()
    check(container.get("workingDir") == "/src", "the image has the source tree and build/ in /src")
    command = container["command"] + container["args"]
    check(command[:2] == ["/bin/sh", "-c"] and len(command) == 3, "expected a /bin/sh -c command")
    script = command[2]
    check(mount_path + "/shard-${JOB_COMPLETION_INDEX}" in script, "the shard must write below the results volume")
    check("./build/jetsim" in script, "the command runs the image's ./build/jetsim")

    with tempfile.TemporaryDirectory(prefix="jetsim-k8s-") as tmp:
        volume = os.path.join(tmp, "volume")
        os.makedirs(volume)
        local = script.replace(mount_path, volume).replace("./build/jetsim", shlex.quote(jetsim))
        for index in range(completions):
            pod_env = dict(os.environ)
            pod_env.update(env)
            pod_env["JETSIM_CAMPAIGN"] = args.campaign
            pod_env["JOB_COMPLETION_INDEX"] = str(index)
            result = subprocess.run(["/bin/sh", "-c", local], cwd=root, env=pod_env, capture_output=True, text=True)
            check(result.returncode == 0,
                  "shard %d exited with %d:\n%s%s" % (index, result.returncode, result.stdout, result.stderr))
            shard = os.path.join(volume, "shard-%d" % index)
            check(os.path.isfile(os.path.join(shard, "campaign.json")), "shard %d wrote no campaign.json" % index)
        merged = os.path.join(volume, "merged")
        shards = [os.path.join(volume, "shard-%d" % i) for i in range(completions)]
        result = subprocess.run([jetsim, "campaign", "--merge"] + shards + ["--out", merged], cwd=root,
                                capture_output=True, text=True)
        check(result.returncode == 0, "merge exited with %d:\n%s%s" % (result.returncode, result.stdout, result.stderr))
        with open(os.path.join(merged, "campaign.json")) as f:
            state = json.load(f)
        runs = state["runs"]
        names = [r["name"] for r in runs]
        per_shard, totals = [], set()
        for index, shard in enumerate(shards):
            with open(os.path.join(shard, "campaign.json")) as f:
                s = json.load(f)
            check(s["shard"] == {"count": completions, "index": index}, "shard %d recorded %s" % (index, s["shard"]))
            per_shard.append(sum(1 for r in s["runs"] if r["status"] != "pending"))
            totals.add(s["total_runs"])
        check(all(n > 0 for n in per_shard), "every shard must run something: %s" % per_shard)
        check(len(totals) == 1, "the shards disagree on the campaign's size: %s" % sorted(totals))
        (total,) = totals
        check(len(names) == len(set(names)), "a run appears twice in the merge")
        check(len(runs) == total and sum(per_shard) == total,
              "merged %d runs from shards of %s, the campaign has %d" % (len(runs), per_shard, total))
        statuses = {r["status"] for r in runs}
        check(statuses == {"survived"}, "run statuses after the merge: %s" % sorted(statuses))
        check(os.path.isfile(os.path.join(merged, "report", "summary.md")), "the merge wrote no report")
        print("k8s_job_test: %d shards ran %s runs; merged %d runs, all survived" % (completions, per_shard, len(runs)))


if __name__ == "__main__":
    main()
