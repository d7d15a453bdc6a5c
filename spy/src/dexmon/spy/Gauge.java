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

    // The trend over the last `windowS` seconds as an envelope: per bucket of windowS / BUCKETS
    // (0.5 s of 5 min, under a pixel of the plot) {first sample's time s, least, largest and last
    // valid I_mean m (NaN: none), 1 if a sample was invalid}. The plot draws at most BUCKETS of
    // them whatever the rate (500 Hz would be 150,000 samples, a paint too slow to show STALE).
    public static final class Trend {
        static final int BUCKETS = 600;
        public final double windowS;
        private final double bucketS;
        private final ArrayDeque<double[]> buckets = new ArrayDeque<>();
        private double lastT = Double.NEGATIVE_INFINITY;

        public Trend(double windowS) {
            this.windowS = windowS;
            this.bucketS = windowS / BUCKETS;
        }

        public void add(long utime, double iMeanM, boolean valid) {
            double t = utime * 1e-6;
            if (t < lastT) buckets.clear(); // the source restarted
            lastT = t;
            double[] b = buckets.peekLast();
            if (b == null || Math.floor(t / bucketS) != Math.floor(b[0] / bucketS)) {
                b = new double[] {t, Double.NaN, Double.NaN, Double.NaN, 0};
                buckets.addLast(b);
            }
            if (!valid || Double.isNaN(iMeanM)) {
                b[4] = 1;
            } else {
                b[1] = Double.isNaN(b[1]) ? iMeanM : Math.min(b[1], iMeanM);
                b[2] = Double.isNaN(b[2]) ? iMeanM : Math.max(b[2], iMeanM);
                b[3] = iMeanM;
            }
            while (buckets.peekFirst()[0] < t - windowS) buckets.removeFirst();
        }

        // A copy: the painter reads it while samples come.
        public double[][] points() {
            double[][] out = new double[buckets.size()][];
            int i = 0;
            for (double[] b : buckets) out[i++] = b.clone();
            return out;
        }
    }
}
