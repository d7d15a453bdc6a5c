package dexmon.spy;

import static org.junit.Assert.assertArrayEquals;
import static org.junit.Assert.assertEquals;

import java.util.Arrays;
import org.junit.Test;

public class GaugeTest {
    static final double NaN = Double.NaN;

    // (warning, critical, I_mean, valid, expected band): the bands are "below the threshold".
    static final Object[][] CASES = {
        {0.30, 0.15, 0.48, true, Gauge.Band.OK},
        {0.30, 0.15, 0.30, true, Gauge.Band.OK},
        {0.30, 0.15, 0.2999, true, Gauge.Band.WARNING},
        {0.30, 0.15, 0.15, true, Gauge.Band.WARNING},
        {0.30, 0.15, 0.1216, true, Gauge.Band.CRITICAL},
        {0.30, 0.15, 0.48, false, Gauge.Band.INVALID},
        {0.30, 0.15, NaN, true, Gauge.Band.INVALID},
        {0.42, 0.20, 0.3841, true, Gauge.Band.WARNING}, // other thresholds, other band
        {NaN, 0.15, 0.2, true, Gauge.Band.OK},            // warning disabled
        {NaN, NaN, 0.2, true, Gauge.Band.UNKNOWN},        // DEXTERITY_LOW disabled
        {0.0, 0.0, 0.2, true, Gauge.Band.UNKNOWN},        // ... as dexmond says it
        {0.0, 0.15, 0.1, true, Gauge.Band.CRITICAL},
    };

    @Test
    public void test_gauge_bands_from_thresholds() {
        for (Object[] c : CASES) {
            Gauge g = new Gauge((double) c[0], (double) c[1], 0.02);
            assertEquals(java.util.Arrays.toString(c), c[4], g.band((double) c[2], (boolean) c[3]));
        }
    }

    @Test
    public void test_gauge_band_colours() {
        assertEquals(0x00B050, Gauge.colour(Gauge.Band.OK));
        assertEquals(0xFFA000, Gauge.colour(Gauge.Band.WARNING));
        assertEquals(0xE00000, Gauge.colour(Gauge.Band.CRITICAL));
        assertEquals(0x8000A0, Gauge.colour(Gauge.Band.INVALID));
        assertEquals(0x707070, Gauge.colour(Gauge.Band.STALE));
    }

    @Test
    public void test_gauge_scale() {
        assertEquals(0.6, new Gauge(0.30, 0.15, 0).fullScaleM, 0);
        assertEquals(0.7, new Gauge(0.45, 0.2, 0).fullScaleM, 1e-12); // 1.5 x 0.45 = 0.675 -> 0.7
        Gauge g = new Gauge(0.30, 0.15, 0);
        assertEquals(0.5, g.fraction(0.3), 1e-12);
        assertEquals(1.0, g.fraction(0.9), 0);
        assertEquals(0.0, g.fraction(-1), 0);
    }

    @Test
    public void test_gauge_from_message() {
        dexmon.dexterity_t d = new dexmon.dexterity_t();
        d.dexterity_low_warning_m = 0.31;
        d.dexterity_low_critical_m = 0.12;
        d.dexterity_low_deadband_m = 0.01;
        Gauge g = Gauge.of(d);
        assertArrayEquals(new double[] {0.31, 0.12, 0.01}, new double[] {g.warningM, g.criticalM, g.deadbandM}, 0);
    }

    @Test
    public void test_gauge_trend_window() {
        Gauge.Trend t = new Gauge.Trend(300);
        for (int s = 0; s <= 600; s += 10) t.add(s * 1000000L, s, s != 500);
        double[][] p = t.points();
        assertEquals(31, p.length); // 300 .. 600 s
        assertEquals(300, p[0][0], 0);
        assertEquals(NaN, p[20][1], 0); // 500 s was invalid
        t.add(0, 1, true);              // the source restarted: the trend starts again
        assertEquals(1, t.points().length);
    }

    // 500 Hz for 5 min: one bucket per 0.5 s (600), each with the least, largest and last
    // I_mean of its 250 samples; an invalid one marks its bucket, and a bucket of invalid ones
    // has no value.
    @Test
    public void test_gauge_trend_envelope() {
        Gauge.Trend t = new Gauge.Trend(300);
        long u0 = 1765000000000000L;
        for (int i = 0; i < 150000; ++i) {
            long u = u0 + i * 2000L;
            t.add(u, 0.3 + 0.1 * Math.sin(i * 0.01), !(i >= 1000 && i < 1250) && i != 3001);
        }
        double[][] p = t.points();
        assertEquals(600, p.length);
        assertEquals(u0 * 1e-6, p[0][0], 1e-6);
        double lo = 1, hi = 0;
        for (int i = 500; i < 750; ++i) {
            lo = Math.min(lo, 0.3 + 0.1 * Math.sin(i * 0.01));
            hi = Math.max(hi, 0.3 + 0.1 * Math.sin(i * 0.01));
        }
        assertArrayEquals(new double[] {lo, hi, 0.3 + 0.1 * Math.sin(749 * 0.01), 0}, Arrays.copyOfRange(p[2], 1, 5),
                          1e-12);
        assertEquals(NaN, p[4][1], 0); // samples 1000..1249: all invalid
        assertEquals(1, p[4][4], 0);
        assertEquals(1, p[12][4], 0);  // sample 3001 invalid, the rest of its bucket valid
        assertEquals(0.3 + 0.1 * Math.sin(3249 * 0.01), p[12][3], 1e-12);
    }
}
