package dexmon.spy;

import static org.junit.Assert.assertArrayEquals;
import static org.junit.Assert.assertEquals;

import org.junit.Test;

public class TicksTest {
    // (lo, hi, at most, step, the tick labels): the trend's I_mean and minutes, ellipsoid extents.
    static final Object[][] CASES = {
        {0.0, 0.6, 7, 0.1, new String[] {"0.0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6"}},
        {0.0, 0.7, 5, 0.2, new String[] {"0.0", "0.2", "0.4", "0.6"}},
        {-5.0, 0.0, 6, 1.0, new String[] {"-5", "-4", "-3", "-2", "-1", "0"}},
        {-27.3, 27.3, 5, 20.0, new String[] {"-20", "0", "20"}},
        {-4.1, 4.1, 7, 2.0, new String[] {"-4", "-2", "0", "2", "4"}},
        {-0.37, 0.37, 5, 0.2, new String[] {"-0.2", "0.0", "0.2"}},
        {-0.12, 0.12, 5, 0.1, new String[] {"-0.1", "0.0", "0.1"}},
        {-0.06, 0.06, 5, 0.05, new String[] {"-0.05", "0.00", "0.05"}},
    };

    @Test
    public void test_ticks_steps_and_labels() {
        for (Object[] c : CASES) {
            double lo = (double) c[0], hi = (double) c[1], step = Ticks.step(hi - lo, (int) c[2]);
            assertEquals(java.util.Arrays.toString(c), (double) c[3], step, 1e-12);
            double[] v = Ticks.values(lo, hi, step);
            String[] got = new String[v.length];
            for (int i = 0; i < v.length; ++i) got[i] = Ticks.label(v[i], step);
            assertArrayEquals(java.util.Arrays.toString(c), (String[]) c[4], got);
        }
    }

    @Test
    public void test_ticks_degenerate() {
        assertEquals(0, Ticks.values(0, 0, Double.NaN).length);
        assertEquals(0, Ticks.values(0, 1, 0).length);
        assertEquals(Double.NaN, Ticks.step(0, 5), 0);
    }
}
