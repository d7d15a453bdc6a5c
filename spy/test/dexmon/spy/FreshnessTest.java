package dexmon.spy;

import static org.junit.Assert.assertEquals;

import org.junit.Test;

public class FreshnessTest {
    // A clock the test moves: monotonic and wall time in step, the wall clock at WALL0_US.
    static final class FakeClock implements Freshness.Clock {
        static final long WALL0_US = 1798111385000000L; // 2026-12-24 11:23:05 UTC
        long monoNs = 5_000_000_000L;

        public long monoNs() { return monoNs; }
        public long wallUs() { return WALL0_US + monoNs / 1000; }
        void advanceS(double s) { monoNs += Math.round(s * 1e9); }
    }

    static final long LOG_US = 1765000000000000L; // a recording's time, a year before the clock

    // Messages every periodS from source time utime0 at `speed` x real time, for durationS.
    static long feed(Freshness f, FakeClock c, long utime0, double periodS, double speed, double durationS) {
        long u = utime0;
        for (double t = 0; t < durationS - 1e-9; t += periodS) {
            f.received(u);
            u += Math.round(periodS * speed * 1e6);
            c.advanceS(periodS);
        }
        return u;
    }

    // (rule, period s, replay speed, bound s): 1.5 periods of what arrives, in [0.5 s, cap].
    static final Object[][] BOUNDS = {
        {Freshness.DEXTERITY, 0.002, 1.0, 0.5},  // 500 Hz: the floor
        {Freshness.DEXTERITY, 0.002, 4.0, 0.5},  // a replay at 4x: the same floor
        {Freshness.DEXTERITY, 0.5, 1.0, 0.75},   // decimated to 2 Hz
        {Freshness.DEXTERITY, 2.0, 1.0, 1.0},    // 0.5 Hz: the cap
        {Freshness.STATUS, 1.0, 1.0, 1.5},       // the shipped 1 Hz
        {Freshness.STATUS, 0.25, 4.0, 0.5},      // 1 Hz of the log at 4x
        {Freshness.STATUS, 60.0, 1.0, 30.0},     // status_period_s 60: the cap
    };

    @Test
    public void test_freshness_bounds_from_the_measured_period() {
        for (Object[] b : BOUNDS) {
            FakeClock c = new FakeClock();
            Freshness f = new Freshness((Freshness.Rule) b[0], c);
            feed(f, c, LOG_US, (double) b[1], (double) b[2], 40 * (double) b[1]);
            assertEquals(java.util.Arrays.toString(b), (double) b[3], f.boundS(), 1e-9);
        }
    }

    @Test
    public void test_freshness_nominal_period_before_two_messages() {
        FakeClock c = new FakeClock();
        Freshness d = new Freshness(Freshness.DEXTERITY, c), s = new Freshness(Freshness.STATUS, c);
        assertEquals(Freshness.State.WAITING, d.age().state);
        assertEquals("no DEXTERITY yet", d.age().text());
        d.received(LOG_US);
        s.received(LOG_US);
        assertEquals(1.0, d.boundS(), 0);
        assertEquals(1.5, s.boundS(), 0);
    }

    // A live replay (the log's time, a year old) at real time and at 4x: live while it comes,
    // STALE just past the bound once it stops, live again with the first message of a new
    // dexmond replaying from the log's start (utime jumps back).
    @Test
    public void test_freshness_replay_stops_and_restarts() {
        for (double speed : new double[] {1.0, 4.0}) {
            FakeClock c = new FakeClock();
            Freshness f = new Freshness(Freshness.DEXTERITY, c);
            feed(f, c, LOG_US, 0.002, speed, 10);
            assertEquals(Freshness.State.LIVE, f.age().state);
            assertEquals(0.002, f.age().ageS, 1e-9); // the log's year adds nothing
            c.advanceS(0.497);
            assertEquals(Freshness.State.LIVE, f.age().state);
            c.advanceS(0.002);
            Freshness.Age a = f.age();
            assertEquals(Freshness.State.STALE, a.state);
            assertEquals("no DEXTERITY for 0.5 s", a.text());
            c.advanceS(14.5);
            assertEquals("no DEXTERITY for 15.0 s", f.age().text());
            f.received(LOG_US);
            assertEquals(Freshness.State.LIVE, f.age().state);
            assertEquals(0.5, f.boundS(), 0); // the gap is one interval of 15: the median stays
        }
    }

    @Test
    public void test_freshness_repeated_message_is_not_live() {
        FakeClock c = new FakeClock();
        Freshness f = new Freshness(Freshness.STATUS, c);
        long u = feed(f, c, LOG_US, 1.0, 1.0, 5) - 1000000;
        for (int i = 0; i < 3; ++i) {
            c.advanceS(1.0);
            f.received(u); // the last message again
        }
        assertEquals(Freshness.State.STALE, f.age().state);
        assertEquals(4.0, f.age().ageS, 1e-9);
    }

    // Stamped by this host's clock: the lag at receipt counts (a backlog delivered late).
    @Test
    public void test_freshness_lag_of_a_live_source() {
        FakeClock c = new FakeClock();
        Freshness f = new Freshness(Freshness.DEXTERITY, c);
        feed(f, c, c.wallUs() - 3000, 0.002, 1.0, 2); // 3 ms behind: live
        assertEquals(Freshness.State.LIVE, f.age().state);
        assertEquals(0.005, f.age().ageS, 1e-6);
        feed(f, c, c.wallUs() - 3000000, 0.002, 1.0, 1); // the same, 3 s late
        Freshness.Age a = f.age();
        assertEquals(Freshness.State.STALE, a.state);
        assertEquals("DEXTERITY 3.0 s behind the clock", a.text());
        feed(f, c, c.wallUs() - 120000000L, 0.002, 1.0, 1); // 2 min: a replay of a recent log
        assertEquals(Freshness.State.LIVE, f.age().state);
        feed(f, c, c.wallUs() + 5000000, 0.002, 4.0, 1); // ahead of the clock (a replay at 4x)
        assertEquals(Freshness.State.LIVE, f.age().state);
    }

    // lcm-spy's last message when the view opens: its receipt's time, not the opening's.
    @Test
    public void test_freshness_seeded_with_lcm_spys_last_message() {
        FakeClock c = new FakeClock();
        Freshness f = new Freshness(Freshness.STATUS, c);
        long rx = c.monoNs;
        c.advanceS(20);
        f.received(LOG_US, rx);
        Freshness.Age a = f.age();
        assertEquals("no STATUS for 20.0 s", a.text());
        assertEquals("11:23:10 UTC", a.since()); // WALL0 + the clock's first 5 s
    }

    @Test
    public void test_freshness_live_text() {
        FakeClock c = new FakeClock();
        Freshness f = new Freshness(Freshness.STATUS, c);
        feed(f, c, LOG_US, 1.0, 1.0, 3);
        c.advanceS(-0.6);
        assertEquals("STATUS 0.4 s old (STALE past 1.5 s)", f.age().text());
    }

    // Nothing since the view opened: waiting for a bound, then STALE (a dead monitor's view).
    @Test
    public void test_freshness_no_message_since_the_view_opened() {
        FakeClock c = new FakeClock();
        Freshness f = new Freshness(Freshness.STATUS, c);
        c.advanceS(1.4);
        assertEquals(Freshness.State.WAITING, f.age().state);
        c.advanceS(0.2);
        Freshness.Age a = f.age();
        assertEquals(Freshness.State.STALE, a.state);
        assertEquals("no STATUS since the view opened 1.6 s ago", a.text());
        assertEquals("the view opened", a.since());
    }
}
