// How old a view's data is, and whether it is STALE: the age of the channel's newest message
// on the plugin's own clock against a bound from the rate the plugin measures (README.md).
//
// The rule, per channel:
// - The age runs from the receipt of the newest message that moved the source's time (its
//   utime differs from the message before: a publisher re-sending its last message is not
//   live), on the plugin's monotonic clock, so a dead monitor's view ages with nothing received.
// - utime adds the data's lag only when it is stamped by this host's clock (within LIVE_WINDOW_S
//   of the wall clock at receipt: a live dexmond on this host; ttl=0 keeps LCM on it): a backlog
//   delivered late is as old as its stamps say. A replay's stamps (a log's time, long past, or
//   running ahead of the clock at 4x) add nothing: its age is the receipt's alone.
// - The bound is 1.5 of the channel's periods (one message missed and half the next: STATUS at
//   1 Hz gives 1.5 s, so each view is STALE within 2 s of the monitor's death), the period
//   being the median interval between the last 16 receipts (a replay at 4x has a quarter of the
//   live one; one long gap does not move it), at least MIN_BOUND_S (below it a busy machine's
//   scheduling would flicker the view) and at most the channel's cap (DEXTERITY 1 s: the pilot
//   reads I_mean off it); before two messages, the channel's nominal period.
// - With no message at all, the age runs from the view's opening: a view opened on a dead
//   monitor turns STALE (the alarm view may hold lcm-spy's last ALARM; it lives on STATUS).
package dexmon.spy;

import java.time.Instant;
import java.time.ZoneOffset;
import java.time.format.DateTimeFormatter;
import java.util.Arrays;

public final class Freshness {
    public enum State { WAITING, LIVE, STALE }

    // The plugin's clocks: monotonic (receipts, ages) and wall (what utime is compared with).
    public interface Clock {
        long monoNs();
        long wallUs();
    }

    public static final Clock SYSTEM = new Clock() {
        public long monoNs() { return System.nanoTime(); }
        public long wallUs() { return System.currentTimeMillis() * 1000; }
    };

    // A channel: the period assumed before one is measured, the cap of the bound (s), the
    // words the view uses for it.
    public static final class Rule {
        final double nominalPeriodS, maxBoundS;
        final String what;

        Rule(double nominalPeriodS, double maxBoundS, String what) {
            this.nominalPeriodS = nominalPeriodS;
            this.maxBoundS = maxBoundS;
            this.what = what;
        }
    }

    public static final double PERIODS = 1.5, MIN_BOUND_S = 0.5, LIVE_WINDOW_S = 60;
    // DEXTERITY: one per sample set (500 Hz at the shipped 2 ms SYNC) or per Nth (decimation).
    public static final Rule DEXTERITY = new Rule(1.0, 1.0, "DEXTERITY");
    // STATUS: publish.status_period_s, 1 s as shipped; the alarm view's sign of the monitor's life.
    public static final Rule STATUS = new Rule(1.0, 30.0, "STATUS");

    static final int INTERVALS = 15;
    private final Rule rule;
    private final Clock clock;
    private final long[] intervalsNs = new long[INTERVALS];
    private final long openNs;
    private int nIntervals, next;
    private boolean any;
    private long lastUtime, rxNs, rxWallUs, lagUs;

    public Freshness(Rule rule, Clock clock) {
        this.rule = rule;
        this.clock = clock;
        this.openNs = clock.monoNs();
    }

    // A message stamped `utime`, received now.
    public synchronized void received(long utime) { received(utime, clock.monoNs()); }

    // A message received at `rxMonoNs` (the monotonic clock; lcm-spy's ChannelData.last_utime x 1000
    // for the message it held when the view opened).
    public synchronized void received(long utime, long rxMonoNs) {
        if (any && utime == lastUtime) return;
        long wallUs = clock.wallUs() - (clock.monoNs() - rxMonoNs) / 1000;
        if (any && rxMonoNs > rxNs) {
            intervalsNs[next] = rxMonoNs - rxNs;
            next = (next + 1) % INTERVALS;
            nIntervals = Math.min(nIntervals + 1, INTERVALS);
        }
        long lag = wallUs - utime;
        lagUs = lag > 0 && lag <= LIVE_WINDOW_S * 1e6 ? lag : 0;
        any = true;
        lastUtime = utime;
        rxNs = rxMonoNs;
        rxWallUs = wallUs;
    }

    // The median interval between receipts, s; the nominal period before one is measured.
    synchronized double periodS() {
        if (nIntervals == 0) return rule.nominalPeriodS;
        long[] v = Arrays.copyOf(intervalsNs, nIntervals);
        Arrays.sort(v);
        return v[nIntervals / 2] * 1e-9;
    }

    public double boundS() { return Math.min(rule.maxBoundS, Math.max(MIN_BOUND_S, PERIODS * periodS())); }

    // What a view draws, taken at one instant.
    public synchronized Age age() {
        double bound = boundS();
        if (!any) {
            double sinceOpenS = (clock.monoNs() - openNs) * 1e-9;
            return new Age(sinceOpenS > bound ? State.STALE : State.WAITING, sinceOpenS, 0, bound, 0, rule.what);
        }
        double ageS = (clock.monoNs() - rxNs) * 1e-9 + lagUs * 1e-6;
        return new Age(ageS > bound ? State.STALE : State.LIVE, ageS, lagUs * 1e-6, bound, rxWallUs, rule.what);
    }

    public static final class Age {
        public final State state;
        public final double ageS, lagS, boundS;
        public final long lastWallUs; // the wall-clock time the newest message was received, 0: none
        final String what;

        Age(State state, double ageS, double lagS, double boundS, long lastWallUs, String what) {
            this.state = state;
            this.ageS = ageS;
            this.lagS = lagS;
            this.boundS = boundS;
            this.lastWallUs = lastWallUs;
            this.what = what;
        }

        public boolean stale() { return state == State.STALE; }

        // "DEXTERITY 0.0 s old (STALE past 0.5 s)", "no DEXTERITY for 4.2 s", "DEXTERITY 3.1 s
        // behind the clock".
        public String text() {
            if (state == State.WAITING) return "no " + what + " yet";
            if (lastWallUs == 0) return String.format("no %s since the view opened %.1f s ago", what, ageS);
            if (state == State.LIVE) return String.format("%s %.1f s old (STALE past %.1f s)", what, ageS, boundS);
            if (lagS > boundS) return String.format("%s %.1f s behind the clock", what, ageS);
            return String.format("no %s for %.1f s", what, ageS);
        }

        // "11:23:05 UTC": when the newest message came ("the view opened" before any).
        public String since() { return lastWallUs == 0 ? "the view opened" : clock(lastWallUs); }
    }

    static String clock(long wallUs) {
        return DateTimeFormatter.ofPattern("HH:mm:ss 'UTC'").withZone(ZoneOffset.UTC)
            .format(Instant.ofEpochMilli(wallUs / 1000));
    }
}
