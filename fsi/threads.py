"""How many Numba threads a run uses (``fluid.numerics.threads``; 0 = auto).

The answer does not depend on it: every parallel loop of ``fsi.fluid`` writes each particle's
result from sums taken in an order fixed by the particles and their neighbour list (the
symmetric pair loop by fixed blocks, `equations.compute_rates_sym`; the others per particle),
so 1, 2 or N threads give bitwise the same run. The thread count is therefore a matter of
speed alone, and the auto setting picks it from the speed it measures.

`ThreadPolicy` is the runner's (``fsi.driver.drive``): a solver never sets the process-wide
thread count. With a count > 0 it uses that many threads (at most ``NUMBA_NUM_THREADS``). With
0 it starts from the cores idle *now* (`idle_cores`: two /proc/stat samples 0.1 s apart; the
1-minute load average lags by a minute, so on a machine that has just become idle it still
counts the finished work, and on one just become busy it does not yet count the new work)
and then measures: a trial runs the next steps alternately on one thread and on every core
(``trial_steps`` each, interleaved so that a change of load hits both alike) and keeps the
count with the shorter median step, preferring fewer threads unless more are ``margin``
faster, and one thread where the choice's mean step is over one thread's by the margin (its
steps stall now and then behind a busy core). The trial is repeated every ``recheck_s``
seconds or ``recheck_steps`` steps, and sooner (10 trial lengths after the last) when the
steps become ``drift`` times slower than the chosen count's own first steps after the trial
(another process took a core). The steps
taken while the run's snapshot writer thread works beside them (``busy``) are in neither a
trial nor that level: they measure the writer, not the machine. (Counted, in the paper's 3D
tank with a snapshot every 163 steps, they started a trial every 60–120 steps, some of which
chose one thread: 6–8 % of the run on one thread.)

Steps are not all alike: one that ends by rebuilding the neighbour list, or starts with a
density re-initialisation, costs 3–4 times a plain one (the paper's 3D tank once its wave
breaks: 13–17 ms against 4.3 ms on two threads, a rebuild every 3–7 steps). Timed together,
the median of a few steps jumps with where the rebuilds fall, so the drift level was crossed
by the flow, not by the machine, and a 5-step trial could find one thread faster because two
threads drew the rebuilds: 550–1 300 of the 16 318 steps ran on one thread. So each step is
classed by the work it did (``work``: the model's counters of list rebuilds and
re-initialisations, read before and after the step): a trial compares the counts on steps of
the class both measured most often (extending itself by a round, at most three times, until
each count has ``trial_steps``//2 + 1 of them), and the drift is judged within each class
against that class's own level. A run on a machine where another process
holds a core therefore runs no slower than on one thread, and one that finds the machine idle
uses every core.

A trial's five steps can miss the stalls of a thread behind a busy core: they come in phases,
as the scheduler places and wakes the threads (the small 2D tank with a core held: two threads
at 0.67–0.77 ms a step in the trial against 0.95 ms on one, then a phase in which most steps
took 10.3–11.3 ms). The chosen count's own level, set from its first steps after the trial, is
then the stalled one, so the drift never fires and the run loses until the next re-check. So
the chosen count is held against what *one thread* did in the trial, class by class: where its
recent steps' median is over one thread's by the margin, or their mean over ``stall`` times
one thread's (a stall of ten steps' length among five), the run falls back to one thread at
once (``fallbacks``). It measures again 10 trial lengths later, or at the due re-check if
that comes first: a machine that became slower as a whole (another process on every core)
also slows the chosen count past one thread's old level, and there more threads may still be
the faster. Where the trials keep choosing a count that then stalls, each fall-back doubles
that wait (up to ``recheck_steps``; a choice that holds to its due re-check resets it), so the
stalls cost a few steps a re-check. ``stall`` = 2 lets a single hiccup of the machine pass (a
1-2 ms pause of the OS among the small tank's five 0.4 ms steps on an idle machine), not a
stall.

Two further effects made two threads 10–40 times slower than one on a machine where another
process held a core: the OpenMP layer Numba uses here spin-waits between parallel regions
(for seconds: libgomp's default when OMP_WAIT_POLICY is ACTIVE), burning the core the other
process needs; and a thread behind a busy core stalls every parallel loop (a barrier waits for
the slowest thread), which the measured choice avoids. Sleeping at once (PASSIVE, no spin)
costs instead a wake-up of the sleeping threads at every parallel region, about 80 µs on this
machine against 8 µs when they spin briefly: on a small 2D tank (2 808 particles) two threads
were then slower than one (1.00 against 0.71 ms a step), and the paper's 3D tank lost 12 % of
its two-thread speed. So ``fsi/__init__.py`` sets ``OMP_WAIT_POLICY=PASSIVE`` with
``GOMP_SPINCOUNT=10000`` (a spin of about 0.1 ms, then sleep; unless the user set them) before
Numba loads the OpenMP runtime: the small tank then runs 0.38 ms a step on two threads, and
with a core held by another process the measured choice stays within 10 % of one thread.
``benchmarks/threads_busy.py`` measures these ways.
"""

from __future__ import annotations

import os
import time
from collections import Counter, deque

import numba
import numpy as np


def usable_cores() -> int:
    """Cores this process may run on (its affinity set)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def max_threads() -> int:
    """The most threads worth using: the usable cores, at most Numba's pool."""
    return max(1, min(usable_cores(), numba.config.NUMBA_NUM_THREADS))


def cpu_times(text: str | None = None) -> tuple[float, float] | None:
    """(idle, total) jiffies of the cores of this process's affinity set, from /proc/stat
    (``text``: its contents, for tests); None where there is no /proc/stat."""
    if text is None:
        try:
            with open("/proc/stat") as f:
                text = f.read()
        except OSError:
            return None
    try:
        mine = os.sched_getaffinity(0)
    except AttributeError:
        mine = None
    idle = total = 0.0
    for line in text.splitlines():
        name, *fields = line.split()
        if not (name.startswith("cpu") and name[3:].isdigit()):
            continue
        if mine is not None and int(name[3:]) not in mine:
            continue
        v = [float(x) for x in fields[:8]]  # user nice system idle iowait irq softirq steal
        idle += v[3] + v[4]
        total += sum(v)
    return (idle, total) if total > 0 else None


def idle_cores(window: float = 0.1, sample=cpu_times, sleep=time.sleep) -> float | None:
    """Cores idle now: the idle share of the usable cores over ``window`` seconds (two
    /proc/stat samples; this process sleeps in between, so it counts other work only), times
    their number. None where /proc/stat cannot be read."""
    a = sample()
    sleep(window)
    b = sample()
    if a is None or b is None or b[1] <= a[1]:
        return None
    return usable_cores() * (b[0] - a[0]) / (b[1] - a[1])


def default_threads(idle: float | None = None) -> int:
    """The first guess of the auto setting: the cores idle now (``idle``, else `idle_cores`),
    rounded, within 1 .. `max_threads`; every core where the idle share cannot be read."""
    most = max_threads()
    if idle is None:
        idle = idle_cores()
        if idle is None:
            return most
    return max(1, min(most, int(idle + 0.5)))


class ThreadPolicy:
    """The thread count of a time loop: fixed (``requested`` > 0) or measured (0; see the
    module docstring). The loop calls `start`, then `step(fn)` for each step, then `stop`;
    `summary` says which counts ran how many steps and what the trials measured.

    ``apply`` sets the count (numba.set_num_threads), ``clock`` reads the time: both are
    parameters so that tests can drive the policy with simulated step times."""

    def __init__(
        self,
        requested: int = 0,
        *,
        trial_steps: int = 5,
        recheck_s: float = 60.0,
        recheck_steps: int = 500,
        margin: float = 0.05,
        drift: float = 1.5,
        stall: float = 2.0,
        most: int | None = None,
        initial: int | None = None,
        apply=numba.set_num_threads,
        clock=time.perf_counter,
    ):
        if requested < 0:
            raise ValueError(f"threads must be >= 0 (0 = auto), not {requested}")
        self.most = max_threads() if most is None else most
        self.auto = requested == 0 and self.most > 1
        self.requested = requested
        # an explicit count is the user's (at most Numba's pool, even beyond the cores)
        self.fixed = min(requested, numba.config.NUMBA_NUM_THREADS) if requested > 0 else 1
        self.trial_steps = trial_steps
        self.recheck_s = recheck_s
        self.recheck_steps = recheck_steps
        self.margin = margin
        self.drift = drift
        self.stall = stall
        self._initial = initial
        #: a callable, True while the run's own background work takes a core (`step`)
        self.busy = None
        #: a callable, the model's counters of the costly parts of a step (a tuple of ints,
        #: e.g. the list rebuilds and the density re-initialisations so far): `step` classes
        #: each step by the work it did (module docstring); None: all steps are alike
        self.work = None
        self._apply = apply
        self._clock = clock
        self.current = self.fixed
        self.used: Counter = Counter()
        self.trials: list[dict] = []
        self.fallbacks: list[dict] = []
        self._plan: list[int] = []
        self._rounds = 0
        self._times: dict[int, dict] = {}
        self._recent: dict = {}  # the chosen count's recent steps, by class
        self._expect: dict = {}  # ... and their level after the trial
        self._one: dict = {}  # one thread's median step in the last trial, by class
        self._since_steps = 0
        self._since_t = 0.0
        self._previous = None
        self._cool = 10 * trial_steps  # the steps a fall-back waits before a trial ...
        self._retry = None  # ... the last one's (None: no fall-back since the last trial)
        self._fell_at = 0  # the steps since the trial at the last fall-back

    def start(self) -> int:
        """Set the first count (the idle cores now, for auto) and plan a trial; returns it."""
        self._previous = numba.get_num_threads()
        if self.auto:
            guess = default_threads() if self._initial is None else self._initial
            self.current = max(1, min(self.most, guess))
            self._plan_trial()
        self._apply(self.current)
        self._since_t = self._clock()
        return self.current

    def stop(self) -> None:
        """Give the process its previous thread count back."""
        if self._previous is not None:
            self._apply(self._previous)
            self._previous = None

    def candidates(self) -> list[int]:
        """The counts a trial compares: one thread, every core, and the idle cores now."""
        return sorted({1, self.most, self.current})

    def _plan_trial(self) -> None:
        cands = self.candidates()
        self._plan = [c for _ in range(self.trial_steps) for c in cands]
        self._rounds = 1
        self._times = {c: {} for c in cands}

    def step(self, fn):
        """Run one step ``fn()`` on the count the policy chooses, timing it. While ``busy()``
        (the run's own background work, e.g. the snapshot writer thread, takes a core) a
        trial waits and the step counts in no measurement: it would time the writer, not the
        machine."""
        busy = self.busy is not None and self.busy()
        n = self._plan[0] if self._plan and not busy else self.current
        if n != self.current:
            self._apply(n)
        before = self.work() if self.work is not None else ()
        t0 = self._clock()
        try:
            return fn()
        finally:
            seconds = self._clock() - t0
            after = self.work() if self.work is not None else ()
            kind = tuple(a - b for a, b in zip(after, before, strict=True))
            self._record(n, seconds, busy, kind)

    def _record(self, n: int, seconds: float, busy: bool = False, kind: tuple = ()) -> None:
        self.used[n] += 1
        if not self.auto:
            return
        if self._plan:
            if busy:
                return
            self._plan.pop(0)
            self._times[n].setdefault(kind, []).append(seconds)
            self.current = n
            if not self._plan:
                if self._common_class()[1] < self.trial_steps // 2 + 1 and self._rounds < 4:
                    self._rounds += 1  # too few steps of one class on every count: a round more
                    self._plan = [c for c in self._times]
                else:
                    self._decide()
            return
        self._since_steps += 1
        if not busy:
            recent = self._recent.setdefault(kind, deque(maxlen=max(self.trial_steps, 3)))
            recent.append(seconds)
            if kind not in self._expect and len(recent) == recent.maxlen:
                self._expect[kind] = float(np.median(recent))  # the chosen count's level
            if self._stalls(recent, kind):
                self._fall_back(kind)
                return
        level = self._expect.get(kind, 0.0)
        slower = (  # not sooner than 10 trials' length after the last: a noisy machine
            level > 0.0  # would otherwise keep the loop measuring
            and self._since_steps >= 10 * self.trial_steps
            and float(np.median(self._recent[kind])) > self.drift * level
        )
        due = (
            self._since_steps >= self.recheck_steps
            or self._clock() - self._since_t >= self.recheck_s
        )
        retry = self._retry is not None and self._since_steps - self._fell_at >= self._retry
        if due and self._retry is None:
            self._cool = 10 * self.trial_steps  # the last choice held: no back-off
        if due or slower or retry:
            self._plan_trial()

    def _stalls(self, recent: deque, kind: tuple) -> bool:
        """Whether the chosen count's recent steps of a class are slower than one thread's
        in the last trial (module docstring): median over it by the margin, or mean over
        ``stall`` times it."""
        one = self._one.get(kind)
        if self.current == 1 or one is None or len(recent) < recent.maxlen:
            return False
        return bool(
            np.median(recent) > (1.0 + self.margin) * one or np.mean(recent) > self.stall * one
        )

    def _fall_back(self, kind: tuple) -> None:
        """One thread from the next step on, and a trial after the back-off's wait (module
        docstring)."""
        recent = self._recent[kind]
        self.fallbacks.append(
            {"step": sum(self.used.values()), "from": self.current, "class": list(kind),
             "ms_per_step": [1e3 * x for x in recent], "one_thread_ms": 1e3 * self._one[kind]}
        )  # fmt: skip
        self.current = 1
        self._apply(1)
        self._expect = {}
        self._recent = {}
        self._retry, self._fell_at = self._cool, self._since_steps
        self._cool = min(2 * self._cool, self.recheck_steps)

    def _common_class(self) -> tuple[tuple | None, int]:
        """The class of steps every count of the trial measured most often, and the fewest
        steps of it a count has (None, 0 where no class is common to all)."""
        classes = set.intersection(*(set(t) for t in self._times.values()))
        if not classes:
            return None, 0
        best = max(classes, key=lambda k: (min(len(t[k]) for t in self._times.values()), k))
        return best, min(len(t[best]) for t in self._times.values())

    def _decide(self) -> None:
        kind, _ = self._common_class()
        if kind is None:  # no class common to every count: all their steps
            steps = {n: [x for v in t.values() for x in v] for n, t in self._times.items()}
        else:
            steps = {n: t[kind] for n, t in self._times.items()}
        med = {n: float(np.median(v)) for n, v in steps.items()}
        best = min(med.values())
        # the fewest threads within the margin of the fastest
        choice = min(n for n, m in med.items() if m <= (1.0 + self.margin) * best)
        # ... unless they stall now and then: with a thread behind a core another process
        # holds, most steps can run as fast as on one thread and some 20 times slower (its
        # barrier waits for the descheduled thread: 0.6 and 13 ms a step against 0.7 ms on one
        # thread, a small 2D tank), so the median wins and the run loses. One thread, then,
        # when the choice's mean step is over one thread's by more than the margin
        mean = {n: float(np.mean(v)) for n, v in steps.items()}
        if 1 in mean and mean[choice] > (1.0 + self.margin) * mean[1]:
            choice = 1
        self._one = {k: float(np.median(v)) for k, v in self._times[1].items()}
        self.current = choice
        self._apply(choice)
        self._expect = {}  # set from the next steps (module docstring)
        self._recent = {}
        self._since_steps = 0
        self._since_t = self._clock()
        self._retry = None
        self.trials.append(
            {"step": sum(self.used.values()), "ms_per_step": {str(n): 1e3 * m for n, m in
                                                             med.items()}, "chosen": choice}
        )  # fmt: skip

    def summary(self) -> dict:
        """The counts used (threads: steps), the policy and its trials (the last 20)."""
        most_used = self.used.most_common(1)[0][0] if self.used else self.current
        return {
            "threads": most_used,
            "threads_used": {str(n): k for n, k in sorted(self.used.items())},
            "thread_policy": {
                "mode": "auto" if self.auto else "fixed",
                "requested": self.requested,
                "cores": self.most,
                "trials": len(self.trials),
                "last_trials": self.trials[-20:],
                "fallbacks": len(self.fallbacks),
                "last_fallbacks": self.fallbacks[-20:],
            },
        }


def for_scene(scene) -> ThreadPolicy:
    """The policy of a scene's ``fluid.numerics.threads``; a structure alone, whose solvers
    do not use Numba's pool, runs on one."""
    return ThreadPolicy(scene.fluid.numerics.threads if scene.has_fluid else 1)
