// The I_mean gauge's model: the DEXTERITY_LOW bands dexmond publishes in every dexterity_t,
// which band a value is in, its colour, the gauge's scale, and the trend of the last minutes.
package dexmon.spy;

import java.util.ArrayDeque;

public final class Gauge {
    public enum Band { OK, WARNING, CRITICAL, INVALID, STALE, UNKNOWN }

    public final double warningM, criticalM, deadbandM; // NaN: that level is disabled (dexmond sends 0)
    public final double fullScaleM;                     // the gauge's top, m

    public Gauge(double warningM, double criticalM, double deadbandM) {
        this.warningM = off(warningM);
        this.criticalM = off(criticalM);
        this.deadbandM = deadbandM;
        double top = 0.6;
        if (!Double.isNaN(this.warningM)) top = Math.max(top, 1.5 * this.warningM);
        this.fullScaleM = Math.ceil(top * 10) / 10;
    }

    // dexterity_t says "disabled" with 0 (no I_mean is below 0): NaN here.
    static double off(double threshold) { return threshold > 0 ? threshold : Double.NaN; }

    public static Gauge of(dexmon.dexterity_t d) {
        return new Gauge(d.dexterity_low_warning_m, d.dexterity_low_critical_m, d.dexterity_low_deadband_m);
    }

    // The band of I_mean (an invalid output has no band: INVALID); no configured level: UNKNOWN.
    public Band band(double iMeanM, boolean valid) {
        if (!valid || Double.isNaN(iMeanM)) return Band.INVALID;
        if (!Double.isNaN(criticalM) && iMeanM < criticalM) return Band.CRITICAL;
        if (!Double.isNaN(warningM) && iMeanM < warningM) return Band.WARNING;
        if (Double.isNaN(criticalM) && Double.isNaN(warningM)) return Band.UNKNOWN;
        return Band.OK;
    }

    public static int colour(Band b) {
        switch (b) {
        case OK: return Palette.OK;
        case WARNING: return Palette.WARNING;
        case CRITICAL: return Palette.CRITICAL;
        case INVALID: return Palette.INVALID;
        case STALE: return Palette.STALE;
        default: return Palette.UNKNOWN;
        }
    }

    // Position of a value on the gauge, 0 (empty) .. 1 (full scale), clamped.
    public double fraction(double m) {
        if (Double.isNaN(m)) return 0;
        return Math.max(0, Math.min(1, m / fullScaleM));
    }

    // The trend: (time s, I_mean m or NaN while invalid) over the last `windowS` seconds.
    public static final class Trend {
        public final double windowS;
        private final ArrayDeque<double[]> points = new ArrayDeque<>();

        public Trend(double windowS) { this.windowS = windowS; }

        public void add(long utime, double iMeanM, boolean valid) {
            double t = utime * 1e-6;
            if (!points.isEmpty() && t < points.peekLast()[0]) points.clear(); // the source restarted
            points.addLast(new double[] {t, valid ? iMeanM : Double.NaN});
            while (points.peekFirst()[0] < t - windowS) points.removeFirst();
        }

        public double[][] points() { return points.toArray(new double[0][]); }
    }
}
