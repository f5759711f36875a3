"""The thread-count policy of fsi/threads.py: fixed counts, the instantaneous idle share, the
measured choice (with simulated step times, so that the outcome is known), and on this
machine with a busy process holding a core (the chosen count never slower than one thread)."""

import os
import subprocess
import sys
import time

import numba
import numpy as np
import pytest

from fsi import threads


class FakeMachine:
    """Simulated step times: seconds per step for each thread count, changeable mid-run."""

    def __init__(self, seconds: dict[int, float]):
        self.seconds = dict(seconds)
        self.now = 0.0
        self.count = 1
        self.log: list[int] = []

    def apply(self, n: int) -> None:
        self.count = n

    def clock(self) -> float:
        return self.now

    def step(self) -> None:
        self.log.append(self.count)
        self.now += self.seconds[self.count]


def policy(machine, requested=0, **kw) -> threads.ThreadPolicy:
    kw.setdefault("most", 2)
    kw.setdefault("initial", 2)
    return threads.ThreadPolicy(requested, apply=machine.apply, clock=machine.clock, **kw)


def test_fixed_count_is_kept_and_capped():
    m = FakeMachine({1: 1.0, 2: 0.5, 4: 0.3})
    n = min(4, numba.config.NUMBA_NUM_THREADS)  # at most Numba's pool
    m.seconds[n] = 0.4
    p = policy(m, requested=4)
    assert p.start() == n
    for _ in range(20):
        p.step(m.step)
    assert set(m.log) == {n}
    assert p.summary()["threads_used"] == {str(n): 20}
    assert p.summary()["thread_policy"]["mode"] == "fixed"
    with pytest.raises(ValueError, match="threads must be >= 0"):
        threads.ThreadPolicy(-1)


def test_idle_cores_from_proc_stat_deltas(monkeypatch):
    # two /proc/stat samples: over the window every core of the affinity set was idle
    cores = sorted(os.sched_getaffinity(0))

    def stat(idle_per_cpu, busy_per_cpu):
        lines = ["cpu  0 0 0 0 0 0 0 0"]
        lines += [f"cpu{c} {busy_per_cpu} 0 0 {idle_per_cpu} 0 0 0 0" for c in cores]
        return "\n".join(lines)

    samples = iter([stat(1000, 5000), stat(1100, 5000)])
    idle = threads.idle_cores(0.0, sample=lambda: threads.cpu_times(next(samples)))
    assert idle == pytest.approx(len(cores))  # every core idle now
    samples = iter([stat(1000, 5000), stat(1050, 5050)])
    idle = threads.idle_cores(0.0, sample=lambda: threads.cpu_times(next(samples)))
    assert idle == pytest.approx(0.5 * len(cores))  # half of each core busy
    assert threads.default_threads(idle=0.2) == 1
    assert threads.default_threads(idle=float(len(cores))) == threads.max_threads()


def test_idle_machine_after_a_busy_minute_runs_on_every_core(monkeypatch):
    # the load average still says "busy" (a minute of work has just ended), the cores are idle
    # now: the first guess (the idle cores) and the measured choice are every core
    monkeypatch.setattr(os, "getloadavg", lambda: (8.0, 8.0, 8.0))
    monkeypatch.setattr(threads, "idle_cores", lambda *a, **k: 2.0)
    monkeypatch.setattr(threads, "max_threads", lambda: 2)
    assert threads.default_threads() == 2
    m = FakeMachine({1: 1.0, 2: 0.55})
    p = policy(m, initial=None)
    assert p.start() == 2
    for _ in range(40):
        p.step(m.step)
    assert p.current == 2
    assert m.log[10:] == [2] * 30  # after the trial of 5 + 5 steps: every core
    assert p.summary()["threads"] == 2


def test_a_busy_core_gives_one_thread_and_a_freed_core_two_again():
    # another process holds a core: two threads are 3x slower than one (a barrier waits for
    # the thread behind the busy core). The trial picks one thread; when the steps of the
    # chosen count get slower than measured (drift) or the re-check is due, it measures again.
    m = FakeMachine({1: 1.0, 2: 3.0})
    p = policy(m, recheck_steps=50, recheck_s=1e9)
    p.start()
    for _ in range(30):
        p.step(m.step)
    assert p.current == 1
    assert m.log[10:] == [1] * 20
    assert sum(m.seconds[c] for c in m.log) <= 30 * 1.0 + 5 * 2.0  # the trial's cost only
    m.seconds = {1: 1.0, 2: 0.55}  # the other process ended
    for _ in range(60):
        p.step(m.step)
    assert p.current == 2 and p.summary()["thread_policy"]["trials"] == 2
    m.seconds = {1: 2.0, 2: 4.0}  # busy again: two threads' steps slower than one thread's
    for _ in range(60):  # in the last trial, so the run falls back to one thread within a
        p.step(m.step)  # trial's length; the due re-check (50 steps) measures again
    s = p.summary()["thread_policy"]
    assert s["fallbacks"] == 1 and m.log[-60 + 5 :].count(2) <= 5  # 5: the re-check's own
    assert p.current == 1 and s["trials"] == 3
    assert m.log[-10:] == [1] * 10


def test_near_equal_counts_prefer_fewer_threads():
    m = FakeMachine({1: 1.0, 2: 0.97})  # within the 5 % margin: one thread, a core freed
    p = policy(m)
    p.start()
    for _ in range(20):
        p.step(m.step)
    assert p.current == 1


class StallingMachine(FakeMachine):
    """Two threads behind a core another process holds: most steps as fast as two threads on
    an idle machine, every ``period``-th one stalled (the barrier waits for the descheduled
    thread)."""

    def __init__(self, seconds, stall: float, period: int):
        super().__init__(seconds)
        self.stall, self.period, self.k = stall, period, 0

    def step(self) -> None:
        super().step()
        if self.count > 1:
            self.k += 1
            if self.k % self.period == 0:
                self.now += self.stall


def test_two_threads_that_stall_now_and_then_give_one_thread():
    """0.6 ms steps on two threads, every third one 13 ms longer (the measured small 2D tank
    with a core held: 0.6 and 13.6 ms against 0.7 ms on one): the median of a 5-step trial
    is two threads', the mean 3.2 ms against 0.7: the policy keeps one thread; without the
    stalls (a plain 0.6 ms) it keeps two."""
    m = StallingMachine({1: 0.7e-3, 2: 0.6e-3}, stall=13e-3, period=3)
    p = policy(m, trial_steps=5)
    p.start()
    for _ in range(12):
        p.step(m.step)
    assert p.trials and p.trials[0]["chosen"] == 1 and p.current == 1
    plain = FakeMachine({1: 0.7e-3, 2: 0.6e-3})
    q = policy(plain, trial_steps=5)
    q.start()
    for _ in range(12):
        q.step(plain.step)
    assert q.current == 2


def test_two_threads_that_begin_to_stall_after_their_trial_fall_back_to_one():
    """The stalls come in phases: two threads at 0.7 ms in the trial against 0.95 ms on one,
    then a phase in which every second step is 10 ms longer (the small 2D tank beside a held
    core, measured in CI: most steps 10.3-11.3 ms). The chosen count's own first steps are
    then the stalled ones, so its drift never fires; held against one thread's steps in the
    trial, the run is back on one thread within a trial's length (5 steps), not at the next
    re-check, and measures again 10 trial lengths later: the stalls now show in the trial,
    which keeps one thread. A single 1.5 ms pause of the machine among two threads' 0.4 ms
    steps (one thread 0.71 ms, an idle machine) is no stall: two threads are kept."""
    m = StallingMachine({1: 0.95e-3, 2: 0.7e-3}, stall=10e-3, period=10**9)
    p = policy(m, trial_steps=5, recheck_steps=10**9, recheck_s=1e9)
    p.start()
    for _ in range(15):
        p.step(m.step)
    assert p.current == 2
    m.period, m.k = 2, 0
    for _ in range(100):
        p.step(m.step)
    s = p.summary()["thread_policy"]
    fell = s["last_fallbacks"][0]
    assert s["fallbacks"] == 1 and fell["step"] <= 15 + 5
    assert fell["from"] == 2 and fell["one_thread_ms"] == pytest.approx(0.95)
    assert m.log[fell["step"] : fell["step"] + 50] == [1] * 50
    assert s["trials"] == 2 and s["last_trials"][1]["chosen"] == 1 and p.current == 1
    assert m.log[fell["step"] :].count(2) <= 5  # the second trial's own two-thread steps

    m = FakeMachine({1: 0.71e-3, 2: 0.4e-3})
    p = policy(m, trial_steps=5, recheck_steps=10**9, recheck_s=1e9)
    p.start()
    for k in range(100):
        m.seconds[2] = 0.4e-3 + (1.5e-3 if k == 50 else 0.0)
        p.step(m.step)
    assert p.summary()["thread_policy"]["fallbacks"] == 0 and m.log[10:] == [2] * 90


def test_a_machine_slower_as_a_whole_falls_back_and_measures_two_threads_again():
    # another process on every core slows one thread and two alike (2.2x): two threads are
    # then slower than one thread was in the trial, so the run falls back, but two threads
    # are still the faster now; the trial 10 trial lengths later finds them again, well
    # before the due re-check (500 steps)
    m = FakeMachine({1: 1.0, 2: 0.5})
    p = policy(m, recheck_s=1e9)
    p.start()
    for _ in range(30):
        p.step(m.step)
    m.seconds = {1: 2.2, 2: 1.1}
    for _ in range(100):
        p.step(m.step)
    s = p.summary()["thread_policy"]
    assert s["fallbacks"] == 1 and s["trials"] == 2 and p.current == 2
    assert m.log[30:].count(1) <= 3 + 50 + 5  # the steps to fall back, the wait, the trial's


class SleeperMachine(FakeMachine):
    """Two threads behind a held core that stall only when they run step after step: after a
    step on one thread (the second thread slept, the scheduler wakes it at once) two threads
    are fast, so every trial, which alternates the counts, finds two threads faster, and
    every second one of their consecutive steps stalls."""

    def __init__(self, seconds, stall: float):
        super().__init__(seconds)
        self.stall, self.run = stall, 0

    def step(self) -> None:
        self.run = self.run + 1 if self.count > 1 and self.log and self.log[-1] > 1 else 0
        super().step()
        if self.run % 2 == 1:
            self.now += self.stall


def test_trials_that_keep_choosing_a_count_that_stalls_back_off():
    # each fall-back doubles the wait before the next trial (50, 100, 200, 400, 500 steps):
    # over 5 000 steps the trials that choose two threads, and the stalls after them, cost
    # 13 fall-backs and the run 1.075 times one thread's time (5 000 x 0.95 ms), where a wait
    # of 50 steps each time costs 77 fall-backs and 1.45 times (measured)
    m = SleeperMachine({1: 0.95e-3, 2: 0.7e-3}, stall=10e-3)
    p = policy(m, trial_steps=5, recheck_s=1e9)
    p.start()
    for _ in range(5000):
        p.step(m.step)
    s = p.summary()["thread_policy"]
    assert all(t["chosen"] == 2 for t in s["last_trials"])
    assert s["fallbacks"] <= 20
    assert m.now <= 1.10 * 5000 * 0.95e-3


def test_recheck_every_minute_of_wall_time():
    m = FakeMachine({1: 1.0, 2: 0.5})
    p = policy(m, recheck_s=60.0, recheck_steps=10**9)
    p.start()
    for _ in range(200):  # 200 steps of ~0.5 s: re-checked about every 120 steps
        p.step(m.step)
    assert p.summary()["thread_policy"]["trials"] == 2


def test_driver_sets_no_state_beyond_the_run():
    # the policy gives the process its thread count back; a solver's constructor sets none
    from fsi.fluid.solver import FluidSolver
    from fsi.scene.cases import hydrostatic_scene

    before = numba.get_num_threads()
    FluidSolver(hydrostatic_scene(dim=2, spacing=0.02, threads=1), warmup=False)
    assert numba.get_num_threads() == before
    p = threads.ThreadPolicy(1)
    p.start()
    assert numba.get_num_threads() == 1
    p.stop()
    assert numba.get_num_threads() == before


SPIN = "while True: pass"


# In the serial tier: beside another test on the other core (the fast tier's second xdist
# worker) the 0.3 ms steps it times are decided by the scheduler, not by the thread count (with
# a second spinner beside it the comparison failed once in 6 runs at 204010e).
@pytest.mark.slow
@pytest.mark.skipif(threads.max_threads() < 2, reason="needs two cores")
def test_with_a_core_held_by_another_process_never_slower_than_one_thread():
    # a spinning process pinned to one core; the auto policy runs a small 2D case. After its
    # first trial the policy's steps (it goes on choosing: its fall-back and re-checks are
    # part of the run) are timed against one thread, interleaved step by step (so that the
    # changing load of a shared machine hits both alike): they must not be slower than one
    # thread beyond the noise of single steps (25 %). Two threads behind a busy core were
    # 10-40 times slower before the measured choice, and a choice held without the fall-back
    # lost once in ~13 runs: a phase of stalls after the trial (median 10.4 ms against 0.95).
    from fsi.fluid.solver import FluidSolver
    from fsi.scene.cases import sloshing_scene

    core = sorted(os.sched_getaffinity(0))[0]
    spin = subprocess.Popen(
        [sys.executable, "-c", SPIN], preexec_fn=lambda: os.sched_setaffinity(0, {core})
    )
    try:
        time.sleep(0.3)
        s = FluidSolver(sloshing_scene(spacing=0.02, amplitude=0.01, duration=10.0))
        p = threads.ThreadPolicy(0, trial_steps=5)
        p.start()
        try:
            for _ in range(15):
                p.step(s.step)
            times = {"auto": [], 1: []}
            for _ in range(20):
                t0 = time.perf_counter()
                p.step(s.step)
                times["auto"].append(time.perf_counter() - t0)
                numba.set_num_threads(1)
                t0 = time.perf_counter()
                s.step()
                times[1].append(time.perf_counter() - t0)
                numba.set_num_threads(p.current)
        finally:
            p.stop()
    finally:
        spin.kill()
        spin.wait()
    summary = p.summary()
    assert summary["thread_policy"]["trials"] >= 1
    assert np.median(times["auto"]) <= 1.25 * np.median(times[1]), (summary, times)


def test_steps_beside_the_runs_own_background_work_count_in_no_measurement():
    # the snapshot writer thread takes a core now and then: while it is busy a trial waits and
    # the steps are in neither a trial nor the level its drift is judged against, so a writer
    # burst that slows two threads 3x neither starts a trial nor is timed as the machine's
    m = FakeMachine({1: 1.0, 2: 0.5})
    p = policy(m, recheck_steps=10**9, recheck_s=1e9)
    writing = [False]
    p.busy = lambda: writing[0]
    p.start()
    for _ in range(20):
        p.step(m.step)
    assert p.current == 2 and p.summary()["thread_policy"]["trials"] == 1
    m.seconds = {1: 1.0, 2: 1.5}  # the writer's burst
    writing[0] = True
    for _ in range(100):
        p.step(m.step)
    assert p.summary()["thread_policy"]["trials"] == 1 and m.log[-100:] == [2] * 100
    m.seconds = {1: 1.0, 2: 0.5}
    writing[0] = False
    p._plan_trial()  # a trial planned while the writer works waits for it
    writing[0] = True
    for _ in range(5):
        p.step(m.step)
    assert m.log[-5:] == [2] * 5 and p.summary()["thread_policy"]["trials"] == 1
    writing[0] = False
    for _ in range(10):
        p.step(m.step)
    assert p.summary()["thread_policy"]["trials"] == 2 and p.current == 2


class FlowMachine(FakeMachine):
    """A flow whose steps are not alike: a step rebuilds the neighbour list with probability
    ``share`` (seeded) and then costs ``factor`` plain steps (the paper's 3D tank once its
    wave breaks: 13–17 ms against 4.3 ms on two threads, the rebuilds in bursts)."""

    def __init__(self, seconds, share: float, factor: float, seed: int = 1):
        super().__init__(seconds)
        self.share, self.factor, self.rebuilds = share, factor, 0
        self.rng = np.random.default_rng(seed)

    def step(self) -> None:
        self.log.append(self.count)
        rebuild = bool(self.rng.random() < self.share)
        self.rebuilds += rebuild
        self.now += self.seconds[self.count] * (self.factor if rebuild else 1.0)

    def work(self) -> tuple[int]:
        return (self.rebuilds,)


def test_steps_classed_by_their_rebuilds_neither_drift_nor_mislead_a_trial():
    # two threads twice as fast as one, 40 % of the steps rebuilding at 3.5 plain ones. Timed
    # together, a trial whose rebuilds fall on the one-thread steps can pick two threads
    # and one whose rebuilds fall on the two-thread steps one thread; the medians of the
    # chosen count's recent steps jump with the rebuilds past the 1.5x drift level. Classed
    # by the work each step did, every trial picks two threads, and only the due re-checks
    # (every 500 steps) measure again.
    m = FlowMachine({1: 1.0, 2: 0.5}, share=0.4, factor=3.5)
    p = policy(m, recheck_s=1e9)
    p.work = m.work
    p.start()
    for _ in range(3000):
        p.step(m.step)
    s = p.summary()
    assert {t["chosen"] for t in s["thread_policy"]["last_trials"]} == {2}
    assert s["thread_policy"]["trials"] <= 3000 // 500 + 1
    assert s["threads_used"]["1"] <= 7 * s["thread_policy"]["trials"]  # the trials' own steps
    # unclassed, the same flow misleads the policy (the reason for the classes)
    m = FlowMachine({1: 1.0, 2: 0.5}, share=0.4, factor=3.5)
    p = policy(m, recheck_s=1e9)
    p.start()
    for _ in range(3000):
        p.step(m.step)
    s = p.summary()
    assert s["thread_policy"]["trials"] > 3000 // 500 + 1 and int(s["threads_used"]["1"]) > 300


def test_a_busy_core_is_found_within_the_class_of_plain_steps():
    # the same flow, then another process takes a core: two threads' plain steps 3x slower
    # than one's; the drift of the plain steps starts a trial that picks one thread.
    m = FlowMachine({1: 1.0, 2: 0.5}, share=0.4, factor=3.5)
    p = policy(m, recheck_steps=10**9, recheck_s=1e9)
    p.work = m.work
    p.start()
    for _ in range(200):
        p.step(m.step)
    assert p.current == 2
    m.seconds = {1: 1.0, 2: 3.0}
    for _ in range(200):
        p.step(m.step)
    assert p.current == 1 and m.log[-100:] == [1] * 100
