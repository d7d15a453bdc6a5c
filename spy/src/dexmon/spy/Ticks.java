// Tick values of a plot's axis (the trend, the ellipsoid's projections): multiples of a step
// of 1, 2 or 5 x 10^n, the smallest step that gives at most the ticks asked for, and labels
// with as many decimals as the step needs.
package dexmon.spy;

public final class Ticks {
    private Ticks() {}

    // The smallest step of 1, 2 or 5 x 10^n with at most maxTicks multiples in a span.
    public static double step(double span, int maxTicks) {
        if (!(span > 0) || maxTicks < 2) return Double.NaN;
        double raw = span / (maxTicks - 1), p = Math.pow(10, Math.floor(Math.log10(raw)));
        for (double m : new double[] {1, 2, 5})
            if (m * p >= raw * (1 - 1e-9)) return m * p;
        return 10 * p;
    }

    // The multiples of the step in [lo, hi], 0 exact.
    public static double[] values(double lo, double hi, double step) {
        if (!(step > 0) || !(hi >= lo)) return new double[0];
        long k0 = (long) Math.ceil(lo / step - 1e-9), k1 = (long) Math.floor(hi / step + 1e-9);
        double[] v = new double[(int) Math.max(0, k1 - k0 + 1)];
        for (int i = 0; i < v.length; ++i) v[i] = (k0 + i) * step + 0.0; // + 0.0: no "-0"
        return v;
    }

    public static double[] values(double lo, double hi, int maxTicks) {
        return values(lo, hi, step(hi - lo, maxTicks));
    }

    // "0.3", "-20", "0.05": the decimals of the step, no more.
    public static String label(double v, double step) {
        int decimals = (int) Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
        return String.format("%." + decimals + "f", Math.abs(v) < step * 1e-9 ? 0.0 : v);
    }
}
