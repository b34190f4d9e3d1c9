"""hsmc.distributed on a local Dask cluster of two worker processes
(offline, no dashboard): the Monte Carlo batch, the fault suite, the
leaderboard and the tuning equal the single-machine calls and the CLI's
files byte for byte, and a worker killed mid-batch changes nothing.

Needs the package's `distributed` extra; scripts/test.sh installs it and
sets HSMC_REQUIRE_DASK=1, so that there a missing Dask fails instead of
skipping."""

import concurrent.futures
import json
import os
import signal
import tempfile
import threading
import time
import unittest

import numpy as np

import hsmc
import hsmc.distributed as hd
from cli_files import cli

try:
    from dask.distributed import Client, LocalCluster
except ImportError:  # pragma: no cover - what HSMC_REQUIRE_DASK guards
    if os.environ.get("HSMC_REQUIRE_DASK") == "1":
        raise
    Client = None

LB = dict(runs=2, seed=100, scenarios="setpoint", conditions="nominal,wind")
LB_FLAGS = ["--runs", "2", "--seed", "100", "--scenarios", "setpoint", "--conditions", "nominal,wind"]


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def same_batch(test, a, b):
    test.assertEqual(list(a), list(b))
    for k in a:
        test.assertEqual(a[k].dtype, b[k].dtype, k)
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


@unittest.skipIf(Client is None, "dask.distributed is not installed (the `distributed` extra)")
class OnTwoWorkers(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=50)
        cls.client = Client(cls.cluster)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.cluster.close()

    def test_montecarlo_in_tasks_is_the_plain_batch(self):
        # 700 runs in tasks of 300: parts cut off the chunk and lane bounds.
        args = ("square", "ahsmc")
        kw = dict(runs=700, seed=5, perturb="mass=0.2,inertia=0.3", duration=2.0)
        plain = hsmc.montecarlo(*args, **kw)
        same_batch(self, hd.montecarlo(self.client, *args, task_runs=300, **kw), plain)
        # Any concurrent.futures.Executor does as well.
        with concurrent.futures.ThreadPoolExecutor(2) as ex:
            same_batch(self, hd.montecarlo(ex, *args, task_runs=256, **kw), plain)

    def test_fault_suite_and_leaderboard_are_the_plain_calls_and_the_cli_files(self):
        faults = hd.faults(self.client, "setpoint", "ahsmc", runs=2, tasks=5)
        self.assertEqual(faults, hsmc.faults("setpoint", "ahsmc", runs=2))
        lb = hd.leaderboard(self.client, tasks=4, **LB)
        self.assertEqual(lb, hsmc.leaderboard(**LB))
        with tempfile.TemporaryDirectory() as d:
            cli("faults", "--scenario", "setpoint", "--controller", "ahsmc", "--runs", "2",
                "--out-dir", "f", cwd=d)
            self.assertEqual(faults["csv"], read(os.path.join(d, "f", "faults_setpoint.csv")))
            self.assertEqual(faults["json"], read(os.path.join(d, "f", "faults_setpoint.json")))
            cli("leaderboard", *LB_FLAGS, "--out-dir", "l", cwd=d)
            for key, name in [("csv", "leaderboard.csv"), ("json", "leaderboard.json"),
                              ("text", "leaderboard.md")]:
                self.assertEqual(lb[key], read(os.path.join(d, "l", name)), name)
            # The CLI's shard files merge with the module's.
            cli("leaderboard", *LB_FLAGS, "--shard", "1/2", "--out-dir", "s", cwd=d)
            mine = hsmc.leaderboard(shard=(2, 2), **LB)
            merged = hsmc.merge([read(os.path.join(d, "s", "leaderboard.shard-1-of-2.json")), mine])
            self.assertEqual(merged, lb)
            # And the module's shard files merge with the CLI's (for the figure).
            with open(os.path.join(d, "s", "leaderboard.shard-2-of-2.json"), "w") as f:
                f.write(mine)
            cli("merge", "--out-dir", "m", "s", cwd=d)
            self.assertEqual(lb["csv"], read(os.path.join(d, "m", "leaderboard.csv")))
            self.assertTrue(os.path.exists(os.path.join(d, "m", "leaderboard.png")))
        self.assertEqual(lb["cells"][0]["controller"], "ahsmc")
        with self.assertRaisesRegex(ValueError, "shard 2 of 3 missing"):
            hsmc.merge([hsmc.faults("setpoint", "ahsmc", runs=2, shard=(i, 3)) for i in (1, 3)])

    def test_tuning_gives_the_toml_of_hsmc_tune(self):
        kw = dict(scenarios="setpoint", objective="rmse", budget=12, seeds=range(1), seed=4)
        on_cluster = hd.tune(self.client, "ihsmc", **kw)
        plain = hsmc.tune("ihsmc", **kw)
        self.assertEqual(on_cluster, plain)
        with tempfile.TemporaryDirectory() as d:
            cli("tune", "--controller", "ihsmc", "--scenarios", "setpoint", "--objective", "rmse",
                "--budget", "12", "--seeds", "0..0", "--seed", "4", "--out", "t.toml", cwd=d)
            self.assertEqual(on_cluster["toml"], read(os.path.join(d, "t.toml")))
            self.assertEqual(on_cluster["convergence_csv"],
                             read(os.path.join(d, "t.convergence.csv")))
        # One candidate, as the search scored it.
        start = hsmc.evaluate("ihsmc", {}, scenarios="setpoint", seeds=[0], objective="rmse")
        self.assertEqual(start, plain["before"])

    def test_a_killed_worker_changes_nothing(self):
        kw = dict(LB, conditions="nominal,wind,dropout,gust")
        plain = hsmc.leaderboard(**kw)
        pids = self.client.run(os.getpid)
        result = {}
        run = threading.Thread(
            target=lambda: result.update(lb=hd.leaderboard(self.client, tasks=12, **kw)))
        run.start()
        # Kill one worker once it is flying a task.
        deadline = time.time() + 60
        victim = None
        while victim is None and time.time() < deadline:
            busy = [w for w, tasks in self.client.processing().items() if tasks]
            victim = pids.get(busy[0]) if busy else None
            time.sleep(0.05)
        self.assertIsNotNone(victim, "no worker took a task")
        os.kill(victim, signal.SIGKILL)
        run.join(300)
        self.assertFalse(run.is_alive())
        self.assertEqual(result["lb"], plain)
        self.assertNotIn(victim, self.client.run(os.getpid).values(),
                         "the killed worker's process is gone (a new one replaced it)")


def _edited(**fields):
    """A one-shard fault suite of one controller and one run, its fields
    replaced."""
    if not hasattr(_edited, "text"):
        _edited.text = hsmc.faults("setpoint", "pid", runs=1, shard=(1, 1))
    s = json.loads(_edited.text)
    s.update(fields)
    return json.dumps(s)


class StudyArguments(unittest.TestCase):
    """Bad arguments of the studies: one line naming the argument."""

    def test_each_bad_argument_is_named(self):
        cases = [
            (lambda: hsmc.faults("setpoint", runs=0), ValueError, "^runs: "),
            (lambda: hsmc.faults("nowhere", runs=1), ValueError, "^scenario: unknown 'nowhere'"),
            (lambda: hsmc.faults("setpoint", runs=1, shard=(3, 2)), ValueError, "^shard: "),
            (lambda: hsmc.faults("setpoint", runs=1, shard=3), TypeError, "^shard: "),
            (lambda: hsmc.leaderboard(runs=1, conditions="calm"), ValueError,
             "^conditions: 'calm' is not a condition"),
            (lambda: hsmc.leaderboard(runs=1, tuned="no/such.toml"), ValueError, "^tuned: cannot read"),
            (lambda: hsmc.merge(["{}"]), ValueError, r"^shards\[0\]: not a shard file"),
            (lambda: hsmc.merge([]), ValueError, "^shards: no shards given"),
            (lambda: hsmc.evaluate("ihsmc", [1.0], seeds=[0]), ValueError, "^gains: needs"),
            (lambda: hsmc.evaluate("ihsmc", {"k9": 1.0}, seeds=[0]), ValueError, "^gains: 'k9' is not a gain"),
            (lambda: hsmc.evaluate("ihsmc", {}, seeds=[0], objective="speed"), ValueError, "^objective: unknown"),
            (lambda: hsmc.evaluate("ihsmc", {}, seeds=[]), ValueError, "^seeds: none given"),
            (lambda: hsmc.tune("ihsmc", seeds=[0, 2]), ValueError, "^seeds: must be consecutive"),
            (lambda: hsmc.tune("ihsmc", budget=5), ValueError, "^budget: "),
            (lambda: hd.montecarlo(None, "square", "ahsmc", task_runs=0), ValueError, "^task_runs: "),
            (lambda: hd.faults(None, "square", tasks=0), ValueError, "^tasks: "),
            (lambda: hd.montecarlo(None, "square", "ahsmc", runs=0), ValueError, "^runs: "),
            # The CLI's caps, and nothing that scores an evaluation of no run.
            (lambda: hsmc.evaluate("ihsmc", {}, seeds=range(10**7)), ValueError, "^seeds: at most 10000"),
            (lambda: hsmc.evaluate("ihsmc", {}, scenarios="", seeds=[0]), ValueError, "^scenarios: none"),
            (lambda: hsmc.tune("ihsmc", scenarios=[], seeds=[0]), ValueError, "^scenarios: none"),
            (lambda: hsmc.faults("setpoint", runs=1, shard=(1, 10**6)), ValueError, "^shard: "),
            (lambda: hsmc.faults("setpoint", "pid", runs=1, shard=(1, 17)), ValueError,
             "^shard: shard 1/17: more shards than the batch's 16 cells"),
            (lambda: hsmc.merge([_edited(cells=10**12)]), ValueError, "^shards: .*cells"),
            (lambda: hsmc.merge([_edited(of=2**64 - 1)]), ValueError, "^shards: .*at most 100000 shards"),
            (lambda: hsmc.merge([_edited(rows=[])]), ValueError, "^shards: .*holds 0 cells"),
            (lambda: hsmc.RigidBody("crazyflie", aero="no"), TypeError, "^aero: "),
            (lambda: hsmc.config(config={"vehicle": {"mass": float("nan")}}), ValueError,
             r"^config: vehicle\.mass = nan: not a finite number"),
            (lambda: hsmc.config(config={"simulation": {"substeps": 2**70}}), ValueError,
             r"^config: simulation\.substeps = .*beyond 64 bits"),
            # A dict's errors name its keys, never a line of a TOML text the
            # caller did not write.
            (lambda: hsmc.config(config={"vehicle": {"mass": "heavy"}}), ValueError,
             r"^config: vehicle\.mass: invalid type"),
            (lambda: hsmc.config(config={"vehicle": {"inertia": [1.0, 2.0]}}), ValueError,
             r"^config: vehicle\.inertia: invalid length"),
        ]
        for call, kind, message in cases:
            with self.subTest(message=message):
                with self.assertRaisesRegex(kind, message) as cm:
                    call()
                self.assertNotIn("\n", str(cm.exception))

    def test_the_search_space_names_the_gains_evaluate_takes(self):
        space = hsmc.tune_space("ihsmc")
        names = [g[0] for g in space]
        self.assertEqual(len(names), len(set(names)))
        for name, paper, lower, upper in space:
            self.assertAlmostEqual(lower * upper, paper * paper, delta=1e-9 * paper * paper)
        by_name = hsmc.evaluate("ihsmc", {names[0]: space[0][1] * 2}, scenarios="setpoint", seeds=[0])
        in_order = [space[0][1] * 2] + [g[1] for g in space[1:]]
        self.assertEqual(by_name, hsmc.evaluate("ihsmc", in_order, scenarios="setpoint", seeds=[0]))
        self.assertNotEqual(by_name, hsmc.evaluate("ihsmc", {}, scenarios="setpoint", seeds=[0]))


if __name__ == "__main__":
    unittest.main()
