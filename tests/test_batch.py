"""Batches of drives on a local Dask cluster (two worker processes on loopback)."""

import os
import re
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import cloudpickle
import dask
import numpy as np
import pandas as pd
import pytest
from distributed.diagnostics.plugin import WorkerPlugin
from distributed.protocol import dumps, to_serialize

from typer.testing import CliRunner

from landnav import InputError, sim
from landnav.cli import app
from landnav.errors import DataWarning
from landnav._core import usable_cores
from landnav.fleet.batch import (WORKER_MEMORY_BYTES, dask_client, default_workers, drive_bytes, local_workers,
                                 longest_first, run_batch, run_drive, shared_text_threads)
from landnav.fleet.manifest import Drive, read_manifest
from landnav.fleet.collect import collect, packed
from landnav.fleet.pinning import worker_cores
from landnav.demo import demo_config_text

N_DRIVES = 8

# dask's own sockets and files are closed by its event loop after the test that used them
pytestmark = [pytest.mark.filterwarnings("ignore::ResourceWarning"),
              pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")]


@pytest.fixture(scope="module")
def fleet(tmp_path_factory):
    d = tmp_path_factory.mktemp("fleet")
    (d / "config.toml").write_text(demo_config_text(sim.GRADES["tactical"]).replace("imu_rate_hz = 200", "imu_rate_hz = 100"))
    lines = ['config = "config.toml"']
    for i in range(N_DRIVES):
        s = sim.simulate("straight", "tactical", 100 + i, rate_hz=100.0, lever_arm_b_m=(0.0, 0.0, -1.0))
        sim.write(s, d / f"drive{i}")
        lines += ["[[drive]]", f'name = "drive{i}"', f'imu = "drive{i}/imu.txt"', f'gnss = "drive{i}/gnss.txt"',
                  f'truth = "drive{i}/truth.nav"']
    (d / "fleet.toml").write_text("\n".join(lines) + "\n")
    return d


@pytest.fixture(scope="module")
def client():
    with dask_client(None, 2) as c:
        yield c


def test_batch_equals_processing_each_drive_alone(fleet, client, tmp_path):
    drives = read_manifest(fleet / "fleet.toml")
    table = run_batch(drives, tmp_path / "batch", client)
    assert list(table.drive) == [f"drive{i}" for i in range(N_DRIVES)] and (table.status == "ok").all()
    assert (table.forward_herr_rms_m < 1.0).all()
    alone = tmp_path / "alone"
    for d in drives[:3]:
        run_drive(d.__dict__, str(alone))
        for f in ("forward.nav", "smoothed.nav", "std.txt", "updates.csv"):
            assert (tmp_path / "batch" / d.name / f).read_bytes() == (alone / d.name / f).read_bytes(), f
    s = pd.read_parquet(tmp_path / "batch" / "summary.parquet")
    assert len(s) == N_DRIVES and {"span_s", "distance_m", "updates_used", "updates_rejected", "wall_s",
                                   "forward_hstd_median_m", "smoothed_herr_max_m", "status"} <= set(s.columns)


def test_a_broken_drive_is_reported_and_the_rest_finish(fleet, client, tmp_path):
    drives = read_manifest(fleet / "fleet.toml")[:4]
    broken = tmp_path / "broken_imu.txt"
    lines = Path(drives[1].imu).read_text().splitlines()
    lines[50] = "garbage"
    broken.write_text("\n".join(lines) + "\n")
    drives[1].imu = str(broken)
    table = run_batch(drives, tmp_path / "b", client)
    assert list(table.status) == ["ok", "failed", "ok", "ok"]
    assert "line 51" in table.error[1] and "broken_imu.txt" in table.error[1]
    # a re-run skips the done drives and retries the failed one only
    again = run_batch(drives, tmp_path / "b", client)
    assert list(again.status) == ["skipped (done)", "failed", "skipped (done)", "skipped (done)"]
    # a drive whose input changed since, or whose overrides did, runs again; the others stay done
    gnss = Path(drives[2].gnss).read_text()
    changed = tmp_path / "gnss_changed.txt"
    changed.write_text(gnss)
    drives[2].gnss = str(changed)
    drives[3].overrides = {"nhc": {"std_m_s": 0.2}}
    third = run_batch(drives, tmp_path / "b", client)
    assert list(third.status) == ["skipped (done)", "failed", "ok", "ok"]
    assert list(run_batch(drives, tmp_path / "b", client).status)[2:] == ["skipped (done)"] * 2


def test_rerun_after_a_killed_batch_finishes_the_missing_drives_only(fleet, tmp_path):
    # the fleet's drives three times over under their own names: after the second drive is done
    # the kill has seconds, not a tenth of one, before the last would be (with 8 drives a loaded
    # machine once let all of them finish first)
    n = 3 * N_DRIVES
    lines = [f'config = "{fleet / "config.toml"}"']
    for k in range(n):
        i = k % N_DRIVES
        lines += ["[[drive]]", f'name = "run{k}"', f'imu = "{fleet}/drive{i}/imu.txt"', f'gnss = "{fleet}/drive{i}/gnss.txt"']
    manifest = tmp_path / "killed.toml"
    manifest.write_text("\n".join(lines) + "\n")
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "landnav", "batch", str(manifest), "--out", str(out), "--workers", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(out.glob("*/done.json"))) < 2:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)   # the batch and its workers, mid-way
    proc.wait()
    done_before = {p.parent.name for p in out.glob("*/done.json")}
    assert 2 <= len(done_before) < n
    with dask_client(None, 2) as c:
        table = run_batch(read_manifest(manifest), out, c)
        # the workers share the cores: their text threads are capped, their freed memory kept
        env = c.run(lambda: {k: os.environ.get(k) for k in ("LANDNAV_THREADS", "MALLOC_TRIM_THRESHOLD_")})
        # and their periodic work is quiet: no sampling profiler, memory checked every second
        quiet = c.run(lambda: (dask.config.get("distributed.worker.profile.enabled"),
                               dask.config.get("distributed.worker.memory.monitor-interval")))
    assert all(e == {"LANDNAV_THREADS": str(max(1, usable_cores() // 2)), "MALLOC_TRIM_THRESHOLD_": str(512 << 20)}
               for e in env.values()), env
    assert set(quiet.values()) == {(False, "1s")}, quiet
    skipped = set(table.drive[table.status == "skipped (done)"])
    assert skipped == done_before and (table.status[~table.drive.isin(skipped)] == "ok").all()


def _thread_cores() -> list[list[int]]:
    """The distinct core sets of all the calling process's threads (a thread ending meanwhile is
    passed over)."""
    sets = set()
    for tid in os.listdir("/proc/self/task"):
        try:
            sets.add(tuple(sorted(os.sched_getaffinity(int(tid)))))
        except ProcessLookupError:
            pass
    return [list(c) for c in sorted(sets)]


def _cores_by_worker_name(c) -> dict:
    """Each local worker's name: the core sets of its threads, and the cores of a task's thread."""
    names = {a: w["name"] for a, w in c.scheduler_info()["workers"].items()}
    threads = c.run(_thread_cores)
    tasks = {a: c.submit(lambda: sorted(os.sched_getaffinity(0)), workers=[a], pure=False, allow_other_workers=False).result()
             for a in names}
    return {names[a]: (threads[a], tasks[a]) for a in names}


@pytest.mark.skipif(not hasattr(os, "sched_getaffinity") or len(os.sched_getaffinity(0)) < 2,
                    reason="needs Linux and two cores this process may use")
def test_text_threads_count_the_cores_this_process_may_use():
    # under taskset (or a container's cpuset) the machine has more cores than the process may
    # use: the core's text threads and a cluster's share-out count the usable ones
    cores = os.sched_getaffinity(0)
    assert usable_cores() == len(cores) and shared_text_threads(1) == len(cores)
    assert shared_text_threads(2) == max(1, len(cores) // 2) and shared_text_threads(1, threads=len(cores) + 1) == 1
    # a process held to one core (its own, so that no thread of this one keeps the affinity)
    r = subprocess.run([sys.executable, "-c", _ONE_CORE], capture_output=True, text=True, timeout=120,
                       preexec_fn=lambda: os.sched_setaffinity(0, {min(cores)}))
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["1", "1", "1", "1", "1", "1"], r.stdout


_ONE_CORE = """
import os
from landnav._core import usable_cores
from landnav.fleet.batch import dask_client, default_workers, shared_text_threads
if __name__ == "__main__":
    print(usable_cores(), shared_text_threads(1), shared_text_threads(2), default_workers())
    with dask_client(None) as c:      # one worker by default, started under the same affinity
        env = c.run(lambda: (os.environ.get("LANDNAV_THREADS"), len(os.sched_getaffinity(0))))
    assert len(env) == 1, env
    print(*next(iter(env.values())))
"""


def _text_threads() -> str | None:
    return os.environ.get("LANDNAV_THREADS")


def test_each_local_cluster_gives_its_workers_its_own_environment(monkeypatch):
    """Dask's nanny lets the spawning process's environment override its configuration and
    copies its variables into that environment for good: a process's first cluster had set
    the text threads of every later one (the benchmark's two-worker clusters ran on two text
    threads each). Each cluster now gives its own, and leaves the environment as it found it."""
    monkeypatch.delenv("LANDNAV_THREADS", raising=False)

    def environ():   # less Dask's marker for its children's process titles, set on purpose
        return {k: v for k, v in os.environ.items() if k != "__DASK_PARENT_PID"}

    before = environ()
    seen = []
    for text in (3, 1):
        with dask_client(None, 1, text_threads=text, pin=False) as c:
            seen.append(set(c.run(_text_threads).values()))
            assert environ() == before    # also while the cluster lives
    assert seen == [{"3"}, {"1"}]
    assert environ() == before
    # two at once, each with its own
    with dask_client(None, 1, text_threads=3, pin=False) as a, dask_client(None, 1, text_threads=1, pin=False) as b:
        assert set(a.run(_text_threads).values()) == {"3"} and set(b.run(_text_threads).values()) == {"1"}
    assert environ() == before
    # LANDNAV_THREADS in this process's environment caps the share, as it caps the core's threads
    monkeypatch.setenv("LANDNAV_THREADS", "1")
    assert shared_text_threads(1) == 1
    for no_cap in ("0", "two", ""):     # what the core takes for no cap, the share takes too
        monkeypatch.setenv("LANDNAV_THREADS", no_cap)
        assert shared_text_threads(1) == usable_cores()


def test_results_come_back_whole_and_unchanged(client):
    row = {"drive": "d", "status": "ok", "error": "", "updates_used": 3, "span_s": 0.1, "wall_s": np.float64(1.5),
           **{f"v{i}": i / 7 for i in range(9)}}
    got, lost = collect(client, client.map(packed, [dict] * 2, [row, row], pure=False))
    assert lost == [] and got == [row, row]
    assert [type(v) for v in got[0].values()] == [type(v) for v in row.values()]
    # why the rows go packed: Dask sends a dict that a worker holds value by value, a frame each;
    # packed, one frame in all
    frames = [len(dumps({"data": to_serialize(x)})) for x in (row, packed(dict, row))]
    assert frames[0] - frames[1] == len(row) - 1, frames


def test_worker_cores_cut_the_cores_into_disjoint_runs():
    assert worker_cores(2, [0, 1]) == [[0], [1]]
    assert worker_cores(3, list(range(8))) == [[0, 1, 2], [3, 4, 5], [6, 7]]
    assert worker_cores(2, [7, 2, 5, 3]) == [[2, 3], [5, 7]]      # the cores this process may use, sorted
    assert worker_cores(4, list(range(6))) == [[0, 1], [2, 3], [4], [5]]
    assert all(type(c) is int for run in worker_cores(2, [0, 1]) for c in run)   # os.sched_setaffinity takes no numpy ints
    assert worker_cores(1, [0, 1]) is None and worker_cores(3, [0, 1]) is None


@pytest.mark.skipif(not hasattr(os, "sched_getaffinity"), reason="core affinity is Linux only")
def test_pinned_local_workers_hold_cores_of_their_own_also_after_a_restart(client):
    cores = sorted(os.sched_getaffinity(0))
    runs = worker_cores(2, cores) or [cores, cores]      # one core: nothing pinned
    with dask_client(None, 2, pin=True) as c:
        for _ in ("started", "restarted"):
            got = _cores_by_worker_name(c)
            assert got == {i: ([runs[i]], runs[i]) for i in (0, 1)}, got
            c.restart()
    # by default the kernel places them
    assert _cores_by_worker_name(client) == {i: ([cores], cores) for i in (0, 1)}


def test_manifest_errors(fleet, tmp_path):
    m = tmp_path / "m.toml"
    m.write_text('config = "%s"\n[[drive]]\nname = "a"\nimu = "nope.txt"\ngnss = "x"\n' % (fleet / "config.toml"))
    with pytest.raises(InputError, match="drive 'a': imu file .*nope.txt not found"):
        read_manifest(m)
    dup = fleet / "dup.toml"
    dup.write_text((fleet / "fleet.toml").read_text().replace('name = "drive1"', 'name = "drive0"'))
    with pytest.raises(InputError, match="duplicate drive name 'drive0'"):
        read_manifest(dup)
    csvm = tmp_path / "m.csv"
    csvm.write_text("name,imu,gnss,config,nhc.std_ms\n"
                    f"d,{fleet}/drive0/imu.txt,{fleet}/drive0/gnss.txt,{fleet}/config.toml,0.05\n")
    from landnav.fleet.manifest import check_overrides
    with pytest.raises(InputError, match="unknown key nhc.std_ms; did you mean 'std_m_s'"):
        check_overrides(read_manifest(csvm), str(csvm))

    # a drive is text files or a recorded drive and its format, never neither, both or half
    imu, gnss = fleet / "drive0" / "imu.txt", fleet / "drive0" / "gnss.txt"
    for body, msg in [
        (f'drive = "{fleet}"\nformat = "nsr"\nimu = "{imu}"\ngnss = "{gnss}"', "either imu and gnss files or a recorded"),
        ('format = "nsr"', "format 'nsr' but no recorded drive"),
        (f'drive = "{fleet}"', "no format for the recorded drive; the formats are nsr, comma2k19, wid"),
        (f'drive = "{fleet}"\nformat = "gopro"', "format 'gopro' for the recorded drive"),
        ('drive = "gone"\nformat = "nsr"', "recorded drive .*gone not found"),
        (f'imu = "{imu}"\ngnss = "{gnss}"', "no config file")]:
        m.write_text(f'[[drive]]\nname = "a"\n{body}\n')
        with pytest.raises(InputError, match=f"drive 'a': {msg}"):
            read_manifest(m)
    m.write_text('format = "comma2k19"\n[[drive]]\nname = "a"\ndrive = "%s"\n' % fleet)
    assert [(d.fmt, d.drive, d.config) for d in read_manifest(m)] == [("comma2k19", str(fleet), "")]
    csvm.write_text(f"name,imu,gnss,config,odometr\nd,{imu},{gnss},{fleet}/config.toml,o.txt\n")
    with pytest.raises(InputError, match=r"unknown columns \['odometr'\]"):
        read_manifest(csvm)
    csvm.write_text(f"name,imu,gnss,config,overrides\nd,{imu},{gnss},{fleet}/config.toml,x\n")   # section.key columns
    with pytest.raises(InputError, match=r"unknown columns \['overrides'\]"):
        read_manifest(csvm)


def test_recorded_drives_of_other_recorders_run_as_landnav_process_runs_each(shared_data, client, tmp_path):
    """A manifest of real drives named by their format (an NSR phone folder and a comma2k19
    segment, neither written by landnav): each drive's results are what `landnav process
    --format` writes for it, byte for byte."""
    m = tmp_path / "fleet.toml"
    m.write_text(f'format = "nsr"\n[[drive]]\nname = "phone"\ndrive = "{shared_data / "nsr-phone-drives" / "20201104_093418"}"\n'
                 f'[[drive]]\nname = "comma"\nformat = "comma2k19"\ndrive = "{shared_data / "comma2k19-seg"}"\n')
    drives = read_manifest(m)
    assert [(d.name, d.fmt, d.config) for d in drives] == [("phone", "nsr", ""), ("comma", "comma2k19", "")]
    # a recorded drive's length for longest_first: all the files of its folder
    assert drive_bytes(drives[1]) == sum(f.stat().st_size for f in Path(drives[1].drive).rglob("*") if f.is_file())
    table = run_batch(drives, tmp_path / "batch", client)
    assert (table.status == "ok").all(), table.error.tolist()
    assert (table.span_s > 50).all() and (table.distance_m > 100).all()
    for d, row in zip(drives, table.to_dict("records")):
        alone = tmp_path / "alone" / d.name
        with warnings.catch_warnings(record=True) as caught:   # the readers' counted damage
            warnings.simplefilter("always", DataWarning)
            r = CliRunner().invoke(app, ["process", "--format", d.fmt, "--drive", d.drive, "--out", str(alone)])
        assert r.exit_code == 0, r.output
        for f in ("forward.nav", "smoothed.nav", "std.txt", "updates.csv"):
            assert (tmp_path / "batch" / d.name / f).read_bytes() == (alone / f).read_bytes(), (d.name, f)
        # the row keeps the warnings that landnav process gives for the drive
        said = [str(w.message) for w in caught if issubclass(w.category, DataWarning)]
        assert row["warnings"] == len(said) and row["warning_text"] == " | ".join(said)
    # the phone's GNSS file holds placeholders for two of its accuracy columns; comma's u-blox none
    assert table.warnings.tolist() == [2, 0] and "Vert Acc hold the one value 100" in table.warning_text[0]


def test_each_thread_records_its_own_data_warnings():
    from concurrent.futures import ThreadPoolExecutor
    from threading import Barrier

    from landnav.errors import recorded_data_warnings, warn_data
    both = Barrier(2)

    def drive(i):
        with recorded_data_warnings() as seen:
            for k in range(3):
                both.wait()   # the two threads warn in turn, interleaved
                warn_data(f"drive {i} problem {k}")
        return seen

    # the filters are one state for the process: set here, not in the threads
    with warnings.catch_warnings(), ThreadPoolExecutor(2) as ex:
        warnings.simplefilter("ignore", DataWarning)
        logs = list(ex.map(drive, (0, 1)))
    assert logs == [[f"drive {i} problem {k}" for k in range(3)] for i in (0, 1)]


def test_unreachable_scheduler_fails_fast():
    t = time.time()
    with pytest.raises(InputError, match="cannot reach the Dask scheduler at tcp://127.0.0.1:1 within 3 s"):
        with dask_client("tcp://127.0.0.1:1", 1, timeout_s=3.0):
            pass
    assert time.time() - t < 10


def test_study_is_reproducible_from_its_seeds(client, tmp_path):
    from landnav.fleet.study import run_study
    a = run_study(["tactical"], [10.0], 2, "city", tmp_path / "a", client)
    b = run_study(["tactical"], [10.0], 2, "city", tmp_path / "b", None)
    pd.testing.assert_frame_equal(a, b)
    rows = pd.read_parquet(tmp_path / "a" / "study.parquet")
    assert len(rows) == 2 * 3 and (rows.forward_max_m > 0).all()


def test_study_inputs_are_checked_before_anything_runs(tmp_path):
    from typer.testing import CliRunner

    from landnav.cli import app
    from landnav.fleet.study import check_study
    check_study(["tactical"], [10.0, 880.0], 1, "city")       # the city drive is 1186 s, the first outage at 300 s
    bad = [(([], [10.0], 1, "city"), "no IMU grade given"),
           ((["nope"], [10.0], 1, "city"), "unknown grade 'nope'"),
           ((["tactical"], [10.0], 1, "nope"), "unknown scenario 'nope'"),
           ((["tactical"], [10.0], 0, "city"), "seeds: 0; at least 1"),
           ((["tactical"], [], 1, "city"), "no outage length given"),
           ((["tactical"], [10.0, 0.0], 1, "city"), "outage length 0 s; it must be a positive"),
           ((["tactical"], [-5.0], 1, "city"), "outage length -5 s"),
           ((["tactical"], [float("nan")], 1, "city"), "outage length nan s"),
           # no outage of it would fit: its rows had been left out of the study without a word
           ((["tactical"], [10.0, 886.0], 1, "city"), "an outage of 886 s does not fit in the 'city' drive (1186 s;"),
           ((["tactical"], [10.0], 1, "straight"), "an outage of 10 s does not fit in the 'straight' drive (278 s;")]
    for args, message in bad:
        with pytest.raises(InputError, match=re.escape(message)):
            check_study(*args)
    # the command line says so at once, before a cluster starts (these had crashed with a KeyError)
    for opt, message in ((["--seeds", "0"], "seeds: 0"), (["--grades", ","], "no IMU grade given"),
                         (["--outage-lengths", "-5"], "outage length -5 s")):
        t = time.time()
        r = CliRunner().invoke(app, ["study", "--out", str(tmp_path / "s"), *opt])
        assert r.exit_code == 2 and message in " ".join(r.output.split()), r.output
        assert time.time() - t < 5 and not (tmp_path / "s").exists()


def test_batch_command_line(fleet, tmp_path):
    from typer.testing import CliRunner
    from landnav.cli import app
    r = CliRunner().invoke(app, ["batch", str(fleet / "fleet.toml"), "--out", str(tmp_path / "o"),
                                 "--scheduler", "tcp://127.0.0.1:1"])
    assert r.exit_code == 2 and "cannot reach the Dask scheduler" in " ".join(r.output.split())
    r = CliRunner().invoke(app, ["batch", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "manifest not found" in r.output
    # no worker: an error at once (a cluster of none had waited for a worker forever)
    for opt in (["--workers", "0"], ["--threads", "0"]):
        r = CliRunner().invoke(app, ["batch", str(fleet / "fleet.toml"), "--out", str(tmp_path / "o"), *opt])
        assert r.exit_code == 2 and "a local cluster needs at least one worker and one thread" in " ".join(r.output.split())


def test_default_workers_one_a_core_as_far_as_the_memory_goes():
    gib = 1 << 30
    assert WORKER_MEMORY_BYTES == 2 * gib
    assert local_workers(8, 64 * gib) == 8 and local_workers(8, 8 * gib) == 4 and local_workers(8, 3 * gib) == 1
    assert local_workers(8, 64 * gib, threads=2) == 4 and local_workers(8, 64 * gib, threads=3) == 2
    assert local_workers(1, 64 * gib) == 1 and local_workers(8, gib) == 1 and local_workers(2, 0) == 1
    from distributed.system import MEMORY_LIMIT
    assert default_workers() == local_workers(usable_cores(), MEMORY_LIMIT)


def test_a_cluster_starts_the_longest_drive_first(fleet, tmp_path):
    # a 20-minute drive listed after three 5-minute ones: on one worker, the drives end in the
    # order they started. "long" is named in letters only: with keys "drive-<name>-<stamp>" it
    # had a task group of its own, which Dask sent to the worker ahead of the others' queue
    long_dir = tmp_path / "long"
    sim.write(sim.simulate("city", "tactical", 7, rate_hz=100.0, lever_arm_b_m=(0.0, 0.0, -1.0)), long_dir)
    drives = read_manifest(fleet / "fleet.toml")[:3]
    long = Drive("long", str(long_dir / "imu.txt"), str(long_dir / "gnss.txt"), drives[0].config)
    drives.append(long)
    assert drive_bytes(long) > 3 * max(drive_bytes(d) for d in drives[:3])
    first = [d.name for d in longest_first(drives)]
    assert first[0] == "long" and sorted(first[1:]) == ["drive0", "drive1", "drive2"]
    ends: dict = {}
    with dask_client(None, 1) as c:
        for listed in (False, True):
            ends[listed] = []
            table = run_batch(drives, tmp_path / f"o{listed}", c, on_end=ends[listed].append,
                              listed_order=listed)
            assert list(table.drive) == ["drive0", "drive1", "drive2", "long"] and (table.status == "ok").all()
    assert ends == {False: first, True: ["drive0", "drive1", "drive2", "long"]}
    # equal sizes keep the listed order
    same = [Drive(f"s{i}", drives[0].imu, drives[0].gnss, drives[0].config) for i in range(4)]
    assert longest_first(same) == same


class _DieOn(WorkerPlugin):
    """A worker plugin that ends its worker's process while the drive ``name`` runs on it."""

    def __init__(self, name):
        self.name = name

    def transition(self, key, start, finish, **kwargs):
        if finish == "executing" and isinstance(key, tuple) and key[1] == self.name:
            # 50 ms on: the worker's batched stream (every 2 ms) has told the scheduler that the
            # drive before ended, so only this one dies with it
            import threading
            threading.Timer(0.05, os._exit, (3,)).start()


def test_a_drive_whose_worker_dies_is_a_failed_row_and_the_others_run(fleet, tmp_path):
    # the last of three on one worker: Dask marks the tasks on a worker that dies as suspect (a
    # drive waiting its turn there too), and with allowed-failures 0 (default 3) a suspect task
    # is lost at once. The two drives before it had ended: their rows, held on the worker until
    # the batch's one gather, die with it, and Dask runs them again on the worker's successor.
    # The one that dies is a 20-minute drive, so that it still runs when its worker ends 50 ms
    # after it starts (a straight drive of the fleet may end before that on a fast machine)
    drives = read_manifest(fleet / "fleet.toml")[:2]
    slow = tmp_path / "slow"
    sim.write(sim.simulate("city", "tactical", 7, rate_hz=100.0, lever_arm_b_m=(0.0, 0.0, -1.0)), slow)
    drives.append(Drive("slow", str(slow / "imu.txt"), str(slow / "gnss.txt"), drives[0].config))
    ended: list = []
    cloudpickle.register_pickle_by_value(sys.modules[__name__])   # the plugin's class, to the workers
    try:
        with dask.config.set({"distributed.scheduler.allowed-failures": 0}), dask_client(None, 1) as c:
            c.register_plugin(_DieOn(drives[2].name))
            table = run_batch(drives, tmp_path / "o", c, on_end=ended.append, listed_order=True)
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert list(table.status) == ["ok", "ok", "failed"] and sorted(ended) == sorted(d.name for d in drives)
    assert table.error[2].startswith("worker lost: KilledWorker") and drives[2].name in table.error[2]
    assert not (tmp_path / "o" / drives[2].name / "done.json").exists()


def test_a_drive_whose_file_is_gone_is_a_failed_row(fleet, client, tmp_path):
    # removed after the manifest was read: sizing the drives for their order does not stop the
    # batch; the drive's own task fails and names the file
    drives = read_manifest(fleet / "fleet.toml")[:2]
    gone = tmp_path / "gone_imu.txt"
    gone.write_bytes(Path(drives[1].imu).read_bytes())
    drives[1].imu = str(gone)
    gone.unlink()
    assert drive_bytes(drives[1]) == Path(drives[1].gnss).stat().st_size
    table = run_batch(drives, tmp_path / "o", client)
    assert list(table.status) == ["ok", "failed"] and "gone_imu.txt" in table.error[1]
