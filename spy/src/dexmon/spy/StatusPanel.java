// The bus-health view (StatusPlugin): the bus state square, the counters, a row per CAN id
// with its health square and frames by verdict, the nodes with their NMT state; the age of
// the newest STATUS, and STALE (Freshness) with the bus lamp grey once it is old.
package dexmon.spy;

import dexmon.monitor_status_t;
import java.awt.Color;
import java.awt.Font;
import java.awt.Graphics;
import java.awt.Graphics2D;
import javax.swing.JPanel;

final class StatusPanel extends JPanel {
    static final int LAMP = 40; // the bus state square at (10, 10), the colour the Xvfb tests read
    private final Freshness fresh = new Freshness(Freshness.STATUS, Freshness.SYSTEM);
    private monitor_status_t last;

    synchronized void update(monitor_status_t m) { update(m, Freshness.SYSTEM.monoNs()); }

    // m, received at rxMonoNs (System.nanoTime's clock, lcm-spy's too).
    synchronized void update(monitor_status_t m, long rxMonoNs) {
        last = m;
        fresh.received(m.utime, rxMonoNs);
    }

    @Override
    protected void paintComponent(Graphics g0) {
        super.paintComponent(g0);
        Graphics2D g = (Graphics2D) g0;
        monitor_status_t m;
        Freshness.Age age;
        synchronized (this) {
            m = last;
            age = fresh.age();
        }
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 16));
        g.setColor(Color.BLACK);
        if (m == null) {
            g.drawString("waiting for a monitor_status_t ...", 20, 30);
            View.drawAge(g, age, 20, 50);
            return;
        }
        drawBody(g, m);
        View.drawAge(g, age, 60, 62);
        if (age.stale()) {
            View.drawStale(g, this, "STALE", age.text() + ", since " + age.since(),
                           "the bus as the last STATUS had it");
            g.setColor(View.rgb(Palette.STALE));
            g.fillRect(10, 10, LAMP, LAMP);
        }
    }

    private void drawBody(Graphics2D g, monitor_status_t m) {
        g.setColor(View.rgb(BusHealth.busColour(m.bus_state)));
        g.fillRect(10, 10, LAMP, LAMP);
        g.setColor(Color.BLACK);
        g.drawString(BusHealth.busState(m.bus_state) + "   " + m.source + " (" + m.protocol + ")   dexmond " + m.version, 60, 28);
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 12));
        g.drawString(String.format("%d frames, %d kernel drops, %d error frames, %d unknown id, %d reopens;  "
                                   + "%d sets, %d partial;  latency p50 %.0f / p99 %.0f / max %.0f us;  uptime %.0f s",
                                   m.frames_total, m.kernel_drops, m.bus_errors, m.frames_unknown_id,
                                   m.interface_reopens, m.sample_sets, m.sample_sets_partial, m.latency_p50_us,
                                   m.latency_p99_us, m.latency_max_us, m.uptime_s), 60, 46);
        String[] head = {"id", "ok", "ok, lost before", "lost", "repeated", "wrong CRC", "invalid"};
        int[] col = {30, 90, 170, 280, 340, 420, 500};
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 12));
        for (int c = 0; c < head.length; ++c) g.drawString(head[c], col[c], 74);
        g.setFont(new Font(Font.MONOSPACED, Font.PLAIN, 12));
        for (int i = 0; i < m.num_ids; ++i) {
            int y = 80 + i * 18;
            g.setColor(View.rgb(BusHealth.idColour(m, i)));
            g.fillRect(10, y + 2, 14, 14);
            g.setColor(Color.BLACK);
            long[] v = {m.frames_ok[i], m.frames_ok_some_lost[i], m.frames_lost[i], m.frames_repeated[i],
                        m.frames_wrong_crc[i], m.frames_invalid[i]};
            g.drawString(String.format("0x%03X", m.can_id[i]), col[0], y + 14);
            for (int c = 0; c < v.length; ++c) g.drawString(Long.toString(v[c]), col[c + 1], y + 14);
        }
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 12));
        g.drawString("nodes", 640, 74);
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 12));
        for (int n = 0; n < m.num_nodes; ++n) {
            int y = 80 + n * 22;
            g.setColor(View.rgb(BusHealth.nodeColour(m.node_nmt_state[n], m.node_lost[n])));
            g.fillRect(640, y + 2, 16, 16);
            g.setColor(Color.BLACK);
            g.drawString(String.format("node %d  %s  %s%s", m.node_id[n], BusHealth.nmt(m.node_nmt_state[n]),
                                       BusHealth.heartbeatAge(m.node_heartbeat_age_s[n]),
                                       m.node_lost[n] ? "  LOST" : m.node_awaited[n] ? "  awaited" : ""), 664, y + 15);
        }
    }
}
