// The dexterity view (DexterityPlugin): draws the newest dexterity_t with Gauge, Ellipsoid
// and Readout, STALE (Freshness) once it is old. The band indicator (the square left of the
// value) is the colour the Xvfb tests read.
package dexmon.spy;

import dexmon.dexterity_t;
import java.awt.BasicStroke;
import java.awt.Color;
import java.awt.Font;
import java.awt.Graphics;
import java.awt.Graphics2D;
import java.awt.RenderingHints;
import java.awt.geom.AffineTransform;
import java.awt.geom.Ellipse2D;
import java.util.List;
import javax.swing.JPanel;

final class DexterityPanel extends JPanel {
    static final int IND_X = 20, IND_Y = 40, IND = 60; // the band indicator square
    private final Gauge.Trend trend = new Gauge.Trend(300);
    private final Freshness fresh = new Freshness(Freshness.DEXTERITY, Freshness.SYSTEM);
    private dexterity_t last;

    synchronized void update(dexterity_t d) { update(d, Freshness.SYSTEM.monoNs()); }

    // d, received at rxMonoNs (System.nanoTime's clock, lcm-spy's too).
    synchronized void update(dexterity_t d, long rxMonoNs) {
        last = d;
        trend.add(d.utime, d.i_mean_m, !Readout.invalid(d));
        fresh.received(d.utime, rxMonoNs);
    }

    @Override
    protected void paintComponent(Graphics g0) {
        super.paintComponent(g0);
        Graphics2D g = (Graphics2D) g0;
        g.setRenderingHint(RenderingHints.KEY_ANTIALIASING, RenderingHints.VALUE_ANTIALIAS_ON);
        dexterity_t d;
        double[][] pts;
        Freshness.Age age;
        synchronized (this) {
            d = last;
            pts = trend.points();
            age = fresh.age();
        }
        View.drawAge(g, age, IND_X, 20);
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 16));
        g.setColor(Color.BLACK);
        if (d == null) {
            fill(g, Palette.UNKNOWN, IND_X, IND_Y, IND, IND);
            g.drawString("waiting for a dexterity_t ...", IND_X + IND + 15, IND_Y + 35);
            return;
        }
        Gauge gauge = Gauge.of(d);
        boolean invalid = Readout.invalid(d);
        Gauge.Band band = age.stale() ? Gauge.Band.STALE : gauge.band(d.i_mean_m, !invalid);
        drawGauge(g, d, gauge, band, invalid);
        drawTrend(g, gauge, pts, 46, 150, 414, 150);
        drawTorque(g, d, 20, 340, 440, 190);
        drawOil(g, d, 20, 560);
        Ellipsoid e = Ellipsoid.of(d);
        double scale = e.scale(230);
        for (int p = 0; p < 3; ++p) drawProjection(g, e, p, scale, 500 + (p % 2) * 250, 30 + (p / 2) * 270, 230);
        drawAxes(g, e, 750, 330);
        if (age.stale()) {
            String was = invalid ? "the last one INVALID" : String.format("the last I_mean %.3f m", d.i_mean_m);
            View.drawStale(g, this, "STALE", age.text() + ", since " + age.since(), was);
            fill(g, Palette.STALE, IND_X, IND_Y, IND, IND); // the indicator stays exact under the veil
        } else if (invalid) {
            drawInvalid(g, d);
            fill(g, Palette.INVALID, IND_X, IND_Y, IND, IND);
        }
    }

    private static void fill(Graphics2D g, int rgb, int x, int y, int w, int h) {
        g.setColor(View.rgb(rgb));
        g.fillRect(x, y, w, h);
    }

    private void drawGauge(Graphics2D g, dexterity_t d, Gauge gauge, Gauge.Band band, boolean invalid) {
        fill(g, Gauge.colour(band), IND_X, IND_Y, IND, IND);
        int x = IND_X + IND + 15, y = IND_Y + 30, w = 440 - IND - 15, h = 30;
        double crit = Double.isNaN(gauge.criticalM) ? 0 : gauge.criticalM;
        double warn = Double.isNaN(gauge.warningM) ? crit : gauge.warningM;
        int xc = x + (int) (w * gauge.fraction(crit)), xw = x + (int) (w * gauge.fraction(warn));
        fill(g, 0xF6C8C8, x, y, xc - x, h);
        fill(g, 0xFBE3B8, xc, y, xw - xc, h);
        fill(g, 0xCDEBD6, xw, y, x + w - xw, h);
        if (!invalid) {
            int xv = x + (int) (w * gauge.fraction(d.i_mean_m));
            fill(g, Gauge.colour(band), x, y + 8, xv - x, h - 16);
            g.setColor(Color.BLACK);
            g.fillRect(xv - 1, y - 4, 3, h + 8);
        }
        g.setColor(Color.BLACK);
        g.drawRect(x, y, w, h);
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 20));
        String v = invalid ? "I_mean: INVALID" + (band == Gauge.Band.STALE ? "  STALE" : "")
                           : String.format("I_mean %.3f m  %s", d.i_mean_m, band);
        g.drawString(v, x, y - 8);
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 11));
        g.drawString(String.format("DEXTERITY_LOW warning %s m, critical %s m; scale 0..%.1f m", num(gauge.warningM),
                                   num(gauge.criticalM), gauge.fullScaleM), x, y + h + 14);
    }

    static String num(double v) { return !(v > 0) ? "off" : Readout.g(v, 3); }

    private static void drawTrend(Graphics2D g, Gauge gauge, double[][] pts, int x, int y, int w, int h) {
        g.setColor(Color.BLACK);
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 11));
        g.drawString("I_mean (m) over the last 5 min", x, y - 4);
        g.drawRect(x, y, w, h);
        drawTrendTicks(g, gauge, x, y, w, h);
        for (double lvl : new double[] {gauge.warningM, gauge.criticalM}) {
            if (Double.isNaN(lvl)) continue;
            int yy = y + h - (int) (h * gauge.fraction(lvl));
            g.setColor(View.rgb(lvl == gauge.criticalM ? Palette.CRITICAL : Palette.WARNING));
            g.drawLine(x, yy, x + w, yy);
        }
        if (pts.length < 2) return;
        double t1 = pts[pts.length - 1][0], t0 = t1 - 300;
        g.setColor(Color.BLACK);
        int px = -1, py = -1;
        for (double[] p : pts) { // Gauge.Trend's buckets: the line through the last values, each min..max
            if (Double.isNaN(p[1])) {
                px = -1;
                continue;
            }
            int qx = x + (int) (w * (p[0] - t0) / 300), qy = y + h - (int) (h * gauge.fraction(p[3]));
            g.drawLine(qx, y + h - (int) (h * gauge.fraction(p[1])), qx, y + h - (int) (h * gauge.fraction(p[2])));
            if (px >= 0) g.drawLine(px, py, qx, qy);
            px = p[4] > 0 ? -1 : qx; // an invalid sample breaks the line
            py = qy;
        }
    }

    // I_mean in m left of the frame, minutes before the newest sample under it.
    private static void drawTrendTicks(Graphics2D g, Gauge gauge, int x, int y, int w, int h) {
        java.awt.FontMetrics fm = g.getFontMetrics();
        double step = Ticks.step(gauge.fullScaleM, 7);
        for (double v : Ticks.values(0, gauge.fullScaleM, step)) {
            int yy = y + h - (int) (h * gauge.fraction(v));
            String l = Ticks.label(v, step);
            g.drawLine(x, yy, x + 4, yy);
            g.drawString(l, x - 3 - fm.stringWidth(l), yy + 4);
        }
        for (double m : Ticks.values(-5, 0, 1.0)) {
            int xx = x + (int) (w * (m + 5) / 5);
            String l = m == 0 ? "now" : Ticks.label(m, 1) + (m == -5 ? " min" : "");
            int lx = Math.max(x + 2, Math.min(xx - fm.stringWidth(l) / 2, x + w - fm.stringWidth(l)));
            g.drawLine(xx, y + h, xx, y + h - 4);
            g.drawString(l, lx, y + h + 14);
        }
    }

    private static void drawTorque(Graphics2D g, dexterity_t d, int x, int y, int w, int h) {
        double[] f = Readout.torqueFractions(d);
        g.setColor(Color.BLACK);
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 11));
        g.drawString("tau_mod / dry bound per joint (TORQUE_BOUND_EXHAUSTED below "
                     + num(d.torque_bound_fraction) + ")", x, y - 4);
        g.drawRect(x, y, w, h);
        int bw = w / (f.length * 2);
        for (int j = 0; j < f.length; ++j) {
            int bx = x + bw / 2 + j * 2 * bw, bh = Double.isNaN(f[j]) ? 0 : (int) (h * Math.max(0, Math.min(1, f[j])));
            fill(g, Readout.torqueColour(f[j], d.torque_bound_fraction), bx, y + h - bh, bw, bh);
            g.setColor(Color.BLACK);
            g.drawString(String.format("J%d %.0f/%.0f", j + 1, d.tau_mod_nm[j], d.tau_mod_dry_nm[j]), bx - 8,
                         y + h + 14);
        }
        if (d.torque_bound_fraction > 0) {
            int yy = y + h - (int) (h * d.torque_bound_fraction);
            g.setColor(View.rgb(Palette.CRITICAL));
            g.drawLine(x, yy, x + w, yy);
        }
    }

    private static void drawOil(Graphics2D g, dexterity_t d, int x, int y) {
        g.setColor(Color.BLACK);
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 13));
        g.drawString(String.format("depth %.0f m   pressure %.2f MPa   oil %s at %.1f °C", d.depth_m, d.pressure_mpa,
                                   d.oil, d.oil_temperature_c), x, y + 20);
        g.drawString("viscosity " + Readout.viscosity(d), x, y + 40);
        g.drawString(String.format("I_mean with the table's oil %.3f m;  manipulability %.3g m³", d.i_mean_table_m,
                                   d.manipulability_m3), x, y + 60);
    }

    private static final Color[] AXIS = {new Color(0xD62728), new Color(0x2CA02C), new Color(0x1F77B4)};

    private static void drawProjection(Graphics2D g, Ellipsoid e, int p, double scale, int x, int y, int size) {
        g.setColor(Color.BLACK);
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 11));
        g.drawString("ellipsoid " + Ellipsoid.PLANE_NAMES[p] + " (m/s²)", x, y + 10);
        int cx = x + size / 2, cy = y + 15 + size / 2;
        g.setColor(Color.LIGHT_GRAY);
        g.drawLine(x, cy, x + size, cy);
        g.drawLine(cx, y + 15, cx, y + 15 + size);
        drawProjectionTicks(g, p, scale, cx, cy, size);
        Ellipsoid.Shadow s = e.shadow(p);
        AffineTransform keep = g.getTransform();
        g.translate(cx + s.cx * scale, cy - s.cy * scale);
        g.rotate(-s.angleRad);
        g.setColor(new Color(0x1F77B4));
        g.setStroke(new BasicStroke(2));
        g.draw(new Ellipse2D.Double(-s.major * scale, -s.minor * scale, 2 * s.major * scale, 2 * s.minor * scale));
        g.setTransform(keep);
        for (int i = 0; i < 3; ++i) {
            double[] a = e.axisInPlane(p, i);
            int ox = cx + (int) Math.round(s.cx * scale), oy = cy - (int) Math.round(s.cy * scale);
            g.setColor(AXIS[i]);
            g.drawLine(ox, oy, ox + (int) Math.round(a[0] * scale), oy - (int) Math.round(a[1] * scale));
        }
        g.setStroke(new BasicStroke(1));
    }

    private static final String[] AXIS_NAMES = {"x", "y", "z"};

    // m/s^2 along the plane's two axes (one scale for the three views), their names at the ends.
    private static void drawProjectionTicks(Graphics2D g, int p, double scale, int cx, int cy, int size) {
        if (!(scale > 0)) return;
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 10));
        java.awt.FontMetrics fm = g.getFontMetrics();
        double half = 0.5 * size / scale, step = Ticks.step(2 * half * 0.9, 5);
        for (double v : Ticks.values(-half * 0.9, half * 0.9, step)) {
            if (v == 0) continue;
            int d = (int) Math.round(v * scale);
            String l = Ticks.label(v, step);
            g.setColor(Color.LIGHT_GRAY);
            g.drawLine(cx + d, cy - 3, cx + d, cy + 3);
            g.drawLine(cx - 3, cy - d, cx + 3, cy - d);
            g.setColor(Color.DARK_GRAY);
            g.drawString(l, cx + d - fm.stringWidth(l) / 2, cy + 14);
            g.drawString(l, cx - 5 - fm.stringWidth(l), cy - d + 4);
        }
        g.drawString(AXIS_NAMES[Ellipsoid.PLANES[p][0]], cx + size / 2 - 8, cy - 4);
        g.drawString(AXIS_NAMES[Ellipsoid.PLANES[p][1]], cx + 5, cy - size / 2 + 10);
    }

    private static void drawAxes(Graphics2D g, Ellipsoid e, int x, int y) {
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 12));
        g.setColor(Color.BLACK);
        g.drawString("semi-axes: a_max, v_max, 1-s reach Dis", x, y + 10);
        for (int i = 0; i < 3; ++i) {
            g.setColor(AXIS[i]);
            g.drawString(String.format("e%d (%.2f, %.2f, %.2f)", i + 1, e.dirs[i][0], e.dirs[i][1], e.dirs[i][2]), x,
                         y + 34 + i * 40);
            g.drawString(String.format("   %.2f m/s²  %.3f m/s  Dis %.3f m", e.semiAxes[i], e.vMax[i], e.dis[i]), x,
                         y + 50 + i * 40);
            int len = (int) Math.round(200 * Math.min(1, e.dis[i] / 1.0)); // 1-s reach, 200 px = 1 m
            g.fillRect(x, y + 54 + i * 40, len, 4);
        }
    }

    private void drawInvalid(Graphics2D g, dexterity_t d) {
        g.setColor(new Color(128, 0, 160, 60));
        g.fillRect(0, 0, getWidth(), getHeight());
        g.setColor(View.rgb(Palette.INVALID));
        g.setStroke(new BasicStroke(6));
        g.drawRect(3, 3, getWidth() - 7, getHeight() - 7);
        g.setStroke(new BasicStroke(1));
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 56));
        g.drawString("INVALID", 520, 620);
        List<String> r = Readout.reasons(d.invalid_reasons);
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 16));
        g.drawString(r.isEmpty() ? "(a value is not finite)" : String.join(", ", r), 520, 650);
    }
}
