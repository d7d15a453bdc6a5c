"""How old a view's data is, and whether it is STALE: the lcm-spy plugins' rule
(spy/src/dexmon/spy/Freshness.java says why) for make demo's live view (demo/live_view.py).

Per channel: the age runs from the receipt of the newest message whose utime differs from the
one before, on the view's monotonic clock; utime adds the data's lag only when it is within
LIVE_WINDOW_S of the wall clock (a live dexmond on this host), never a replay's log time or a
replay running ahead of the clock; STALE past 1.5 of the median interval between the last 16
receipts, at least MIN_BOUND_S, at most the channel's cap (DEXTERITY 1 s); the nominal period
before two messages; with none, the age runs from the view's start."""
import statistics
import time
from datetime import datetime, timezone

PERIODS, MIN_BOUND_S, LIVE_WINDOW_S, INTERVALS = 1.5, 0.5, 60.0, 15
WAITING, LIVE, STALE = "WAITING", "LIVE", "STALE"


class Rule:
    def __init__(self, nominal_period_s, max_bound_s, what):
        self.nominal_period_s, self.max_bound_s, self.what = nominal_period_s, max_bound_s, what


DEXTERITY = Rule(1.0, 1.0, "DEXTERITY")
STATUS = Rule(1.0, 30.0, "STATUS")


class Age:
    def __init__(self, state, age_s, lag_s, bound_s, last_wall_s, what):
        self.state, self.age_s, self.lag_s, self.bound_s = state, age_s, lag_s, bound_s
        self.last_wall_s, self.what = last_wall_s, what

    @property
    def stale(self):
        return self.state == STALE

    def text(self):
        """"DEXTERITY 0.0 s old (STALE past 0.5 s)", "no DEXTERITY for 4.2 s", ..."""
        if self.state == WAITING:
            return f"no {self.what} yet"
        if self.last_wall_s is None:
            return f"no {self.what} since the view started {self.age_s:.1f} s ago"
        if self.state == LIVE:
            return f"{self.what} {self.age_s:.1f} s old (STALE past {self.bound_s:.1f} s)"
        if self.lag_s > self.bound_s:
            return f"{self.what} {self.age_s:.1f} s behind the clock"
        return f"no {self.what} for {self.age_s:.1f} s"

    def since(self):
        """"11:23:05 UTC": when the newest message came."""
        if self.last_wall_s is None:
            return "the view started"
        return datetime.fromtimestamp(self.last_wall_s, timezone.utc).strftime("%H:%M:%S UTC")


class Freshness:
    def __init__(self, rule, mono=time.monotonic, wall=time.time):
        self.rule, self.mono, self.wall = rule, mono, wall
        self.open_s = mono()
        self.intervals = []
        self.last_utime = self.rx_s = self.rx_wall_s = None
        self.lag_s = 0.0

    def received(self, utime):
        """A message stamped utime (us since the epoch), received now."""
        if self.last_utime is not None and utime == self.last_utime:
            return
        rx = self.mono()
        if self.rx_s is not None and rx > self.rx_s:
            self.intervals = (self.intervals + [rx - self.rx_s])[-INTERVALS:]
        self.rx_wall_s = self.wall()
        lag = self.rx_wall_s - utime * 1e-6
        self.lag_s = lag if 0 < lag <= LIVE_WINDOW_S else 0.0
        self.last_utime, self.rx_s = utime, rx

    def period_s(self):
        return statistics.median_high(self.intervals) if self.intervals else self.rule.nominal_period_s

    def bound_s(self):
        return min(self.rule.max_bound_s, max(MIN_BOUND_S, PERIODS * self.period_s()))

    def age(self):
        bound = self.bound_s()
        if self.rx_s is None:
            since_open = self.mono() - self.open_s
            return Age(STALE if since_open > bound else WAITING, since_open, 0.0, bound, None, self.rule.what)
        age = self.mono() - self.rx_s + self.lag_s
        return Age(STALE if age > bound else LIVE, age, self.lag_s, bound, self.rx_wall_s, self.rule.what)
