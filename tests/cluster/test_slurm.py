"""The workflow through a real Slurm: tests/cluster/scene.yaml run with profiles/slurm
against the one-node Slurm of scripts/local-slurm.sh, compared with a local run.

One module-scoped scenario (about 20 jobs of work): a local `snakemake --cores 2` run
and a Slurm run start together; the Slurm run's CP job is cancelled with scancel while
LAMMPS runs; a second Slurm invocation finishes the scene. The tests then read the
record of what happened: the plugin's per-job Slurm logs (which rules each Slurm job ran)
and Slurm's job completion log (state and request of each job).

Without a reachable Slurm the tests skip with the reason, except under CI (env var CI
set), where they fail: .ci/run starts the local Slurm, so its absence there is a bug.
"""

import os
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENE = Path(__file__).with_name("scene.yaml")
PROFILE = REPO / "profiles" / "slurm"
SLURM_DIR = Path(os.environ.get("FRACPACK_SLURM_DIR", "/var/lib/fracpack-slurm"))
JOBCOMP = SLURM_DIR / "log" / "jobcomp.txt"
# the tables need every packing, curve and pore file; the figures are left out (time)
TARGETS = ["results/tables/exponents.csv", "results/tables/pores.csv"]
CP_TRIAL = Path("results/slurm-cp/trial-0")
UP_STATES = ("idle", "mixed", "allocated", "completing")
TIMEOUT = 900   # seconds for one snakemake invocation


def slurm_problem():
    """Why the local Slurm cannot take this test's jobs (a sentence), or None."""
    if shutil.which("sinfo") is None:
        return "sinfo is not installed"
    try:
        proc = subprocess.run(["sinfo", "--noheader", "--Node", "--format=%T %c"],
                              capture_output=True, text=True, timeout=30)
    except subprocess.TimeoutExpired:
        return "sinfo did not answer within 30 s"
    if proc.returncode != 0:
        return f"sinfo failed: {proc.stderr.strip()}"
    nodes = [line.split() for line in proc.stdout.splitlines() if line.strip()]
    if not nodes or nodes[0][0].rstrip("*~#") not in UP_STATES:
        return f"the Slurm node is not up: sinfo says {proc.stdout.strip()!r}"
    if not JOBCOMP.parent.is_dir():
        return f"this Slurm is not the one of scripts/local-slurm.sh (no {JOBCOMP.parent})"
    return None


@pytest.fixture(scope="module")
def node_cpus():
    problem = slurm_problem()
    if problem:
        message = f"{problem}; start it with `bash scripts/local-slurm.sh start`"
        if os.environ.get("CI"):
            pytest.fail(f"CI: the local Slurm is not reachable: {message}")
        pytest.skip(f"no local Slurm: {message}")
    out = subprocess.run(["sinfo", "--noheader", "--Node", "--format=%c"],
                         capture_output=True, text=True, check=True).stdout
    return int(out.split()[0])


def snakemake_argv(workdir, *extra):
    # the targets first: --configfile takes every word after it
    return [sys.executable, "-m", "snakemake", *TARGETS, "-s", str(REPO / "Snakefile"),
            "--directory", str(workdir), "--configfile", str(workdir / "config.yaml"), *extra]


def slurm_argv(workdir, cpus):
    # --cores: the whole cluster is this one node, so a group job may not be wider;
    # status checks every few seconds instead of the plugin's 40 s; keep every job's log
    return snakemake_argv(workdir, "--profile", str(PROFILE), "--cores", str(cpus),
                          "--slurm-init-seconds-before-status-checks", "2",
                          "--slurm-keep-successful-logs")


class Run:
    """A snakemake process whose merged output is collected while it runs."""

    def __init__(self, argv):
        self.lines = []
        self.proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True)
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line)

    @property
    def output(self):
        return "".join(self.lines)

    def wait(self):
        try:
            self.proc.wait(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise AssertionError(f"snakemake ran past {TIMEOUT} s:\n{self.output[-3000:]}")
        self._reader.join()
        return self.proc.returncode


def submitted_jobs(output):
    """{Slurm job id: the plugin's log file of that job} from snakemake's output."""
    return {jobid: Path(log) for jobid, log in
            re.findall(r"submitted with SLURM jobid (\d+) \(log: (.+?)\)\.?$", output, re.M)}


def executed_jobs(text, finished_only=False):
    """{(rule, wildcards): resources} of the job blocks that snakemake printed.

    resources: {"threads": int, "mem_mb": int, "runtime": int} where printed.
    finished_only: only the jobs whose "Finished jobid" line is there too.
    """
    jobs = {}
    for block in re.split(r"\n(?=\s*(?:local)?rule \w+:)", text):
        head = re.match(r"\s*(?:local)?rule (\w+):", block)
        if not head:
            continue
        jobid = re.search(r"^\s*jobid: (\d+)$", block, re.M)
        if finished_only and f"Finished jobid: {jobid.group(1)} (Rule: {head.group(1)})" \
                not in text:
            continue
        wildcards = re.search(r"^\s*wildcards: (.*)$", block, re.M)
        threads = re.search(r"^\s*threads: (\d+)$", block, re.M)
        res = {"threads": int(threads.group(1)) if threads else 1}
        for key in ("mem_mb", "runtime"):
            found = re.search(rf"^\s*resources: .*\b{key}=(\d+)", block, re.M)
            if found:
                res[key] = int(found.group(1))
        jobs[(head.group(1), wildcards.group(1) if wildcards else "")] = res
    return jobs


def jobcomp_records(workdir):
    """{job id: record} of Slurm's job completion log for jobs run in ``workdir``."""
    records = {}
    for line in JOBCOMP.read_text().splitlines():
        rec = dict(field.split("=", 1) for field in line.split() if "=" in field)
        if rec.get("WorkDir") == str(workdir):
            records[rec["JobId"]] = rec
    return records


def tres_mem_mb(rec):
    mem = re.search(r"mem=(\d+)M", rec["Tres"])
    return int(mem.group(1))


def result_files(root):
    """The packings, curves, pore files and tables under root/results, relative."""
    return sorted(p.relative_to(root) for p in (root / "results").rglob("*")
                  if p.is_file() and (p.suffix in (".h5", ".gsd") or p.parent.name == "tables"))


@pytest.fixture(scope="module")
def scene(node_cpus, tmp_path_factory):
    local_dir = tmp_path_factory.mktemp("local")
    slurm_dir = tmp_path_factory.mktemp("slurm")
    for d in (local_dir, slurm_dir):
        shutil.copy(SCENE, d / "config.yaml")
    t0 = time.monotonic()
    local = Run(snakemake_argv(local_dir, "--cores", "2"))
    first = Run(slurm_argv(slurm_dir, node_cpus))

    # cancel the CP job while LAMMPS writes its thermo table (mid-run, before the packing)
    thermo = slurm_dir / CP_TRIAL / "packing.lammps" / "thermo.txt"
    cancelled = None
    deadline = time.monotonic() + TIMEOUT
    while cancelled is None and time.monotonic() < deadline and first.proc.poll() is None:
        cp_jobs = [j for j, log in submitted_jobs(first.output).items()
                   if "rule_cp_packing" in str(log)]
        if cp_jobs and thermo.exists() and len(thermo.read_text().splitlines()) >= 5:
            assert not (slurm_dir / CP_TRIAL / "packing.h5").exists()
            subprocess.run(["scancel", cp_jobs[0]], check=True)
            cancelled = cp_jobs[0]
        time.sleep(0.2)
    assert cancelled, f"the CP job was never caught running:\n{first.output[-3000:]}"
    first_rc = first.wait()
    assert local.wait() == 0, local.output[-3000:]
    second = Run(slurm_argv(slurm_dir, node_cpus))
    assert second.wait() == 0, second.output[-3000:]
    return {"local": local_dir, "slurm": slurm_dir, "cancelled": cancelled,
            "first": first.output, "first_rc": first_rc, "second": second.output,
            "local_output": local.output, "seconds": time.monotonic() - t0}


def test_every_job_ran_in_slurm(scene):
    local_jobs = set(executed_jobs(scene["local_output"])) - {("all", "")}
    records = jobcomp_records(scene["slurm"])
    ran_in_slurm = set()
    for output in (scene["first"], scene["second"]):
        # the submitting process runs no rule itself, only the target rule `all`
        assert set(re.findall(r"^localrule (\w+):", output, re.M)) <= {"all"}
        for jobid, log in submitted_jobs(output).items():
            assert jobid in records, f"Slurm job {jobid} is not in {JOBCOMP}"
            # a cancelled job counts with the rules it finished before the cancel
            finished_only = records[jobid]["JobState"] != "COMPLETED"
            ran_in_slurm |= set(executed_jobs(log.read_text(), finished_only))
    assert ran_in_slurm == local_jobs
    # several rules' jobs share a Slurm job (the profile's groups)
    assert len(submitted_jobs(scene["first"] + scene["second"])) < len(local_jobs)


def test_job_requests_are_the_rules_resources(scene, node_cpus):
    """threads -> CPUs, mem_mb -> memory, runtime -> time limit (minutes)."""
    rules = executed_jobs(scene["local_output"])
    records = jobcomp_records(scene["slurm"])
    checked = 0
    for jobid, log in submitted_jobs(scene["first"] + scene["second"]).items():
        rec, jobs = records[jobid], executed_jobs(log.read_text())
        wanted = [rules[job] for job in jobs]
        cpus, mem, limit = int(rec["ProcCnt"]), tres_mem_mb(rec), int(rec["TimeLimit"])
        assert max(w["threads"] for w in wanted) <= cpus <= node_cpus
        assert mem >= max(w["mem_mb"] for w in wanted)
        if len(jobs) == 1:
            assert (cpus, mem, limit) == (wanted[0]["threads"], wanted[0]["mem_mb"],
                                          wanted[0]["runtime"])
            checked += 1
        if len(jobs) > 1 and sum(w["threads"] < node_cpus for w in wanted) <= 1:
            # no two of these jobs fit on the node together, so the group runs them one
            # after the other: the time limits add up
            assert limit == sum(w["runtime"] for w in wanted)
    assert checked >= 3


def test_cancelled_job_reruns_cleanly(scene):
    records = jobcomp_records(scene["slurm"])
    assert records[scene["cancelled"]]["JobState"] == "CANCELLED"
    assert scene["first_rc"] != 0
    reruns = [j for j, log in submitted_jobs(scene["second"]).items()
              if ("cp_packing", "case=slurm-cp, trial=0") in executed_jobs(log.read_text())]
    assert len(reruns) == 1 and records[reruns[0]]["JobState"] == "COMPLETED"
    # what the first invocation finished is kept, not made again: the start packing of
    # the cancelled CP run too (it is a job of its own)
    finished_first = set()
    for jobid, log in submitted_jobs(scene["first"]).items():
        finished_first |= set(executed_jobs(log.read_text(), finished_only=True))
    assert ("cp_start", "case=slurm-cp, trial=0") in finished_first
    assert not finished_first & set(executed_jobs(scene["second"]))
    dry = subprocess.run(snakemake_argv(scene["slurm"], "-n"), capture_output=True, text=True)
    assert dry.returncode == 0 and "Nothing to be done" in dry.stdout + dry.stderr


def test_outputs_are_those_of_a_local_run(scene):
    local, slurm = scene["local"], scene["slurm"]
    files = result_files(local)
    assert files == result_files(slurm)
    assert {p.suffix for p in files} >= {".h5", ".csv"}
    for rel in files:
        assert (local / rel).read_bytes() == (slurm / rel).read_bytes(), rel
    print(f"\nscene through Slurm and locally: {scene['seconds']:.0f} s")
