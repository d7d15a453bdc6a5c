// The standing-alarm view (AlarmPlugin). Each row starts with two 18-px squares the Xvfb test
// reads: the priority colour, then the state colour (AlarmList). The monitor lamp (top left)
// is green while the monitor's STATUS comes (ALARM is only sent on changes and repeated for
// standing alarms: its silence says nothing), grey with "MONITOR SILENT since ..." once that is
// STALE (Freshness).
package dexmon.spy;

import dexmon.alarm_t;
import dexmon.monitor_status_t;
import java.awt.Color;
import java.awt.Font;
import java.awt.Graphics;
import java.awt.Graphics2D;
import java.util.List;
import javax.swing.JPanel;

final class AlarmPanel extends JPanel {
    static final int ROW0 = 70, ROW_H = 28, MARK = 18, MARK_X = 10; // the markers' geometry
    static final int LAMP = 20;                                      // the monitor lamp at (10, 8)
    private final AlarmList list = new AlarmList();
    private final Freshness fresh = new Freshness(Freshness.STATUS, Freshness.SYSTEM);
    private long now;
    private monitor_status_t status;

    synchronized void add(alarm_t a) {
        list.add(a);
        now = Math.max(now, a.utime);
    }

    synchronized void status(monitor_status_t s) {
        status = s;
        now = Math.max(now, s.utime);
        fresh.received(s.utime);
    }

    @Override
    protected void paintComponent(Graphics g0) {
        super.paintComponent(g0);
        Graphics2D g = (Graphics2D) g0;
        List<alarm_t> rows;
        monitor_status_t st;
        long t;
        Freshness.Age age;
        synchronized (this) {
            rows = list.standing();
            st = status;
            t = now;
            age = fresh.age();
        }
        drawHeader(g, rows.size(), st, age);
        drawRows(g, rows, t);
        if (age.stale()) {
            View.drawStale(g, this, "MONITOR SILENT", "since " + age.since() + ": " + age.text(),
                           "the alarms as they stood then");
            fill(g, Palette.STALE);
        }
    }

    private void fill(Graphics2D g, int rgb) {
        g.setColor(View.rgb(rgb));
        g.fillRect(10, 8, LAMP, LAMP);
    }

    private void drawHeader(Graphics2D g, int n, monitor_status_t st, Freshness.Age age) {
        fill(g, age.state == Freshness.State.LIVE ? Palette.OK : age.stale() ? Palette.STALE : Palette.UNKNOWN);
        g.setColor(Color.BLACK);
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 16));
        g.drawString(n + " standing alarm" + (n == 1 ? "" : "s"), 40, 22);
        View.drawAge(g, age, 40, 40);
        g.setColor(Color.BLACK);
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 12));
        if (st != null)
            g.drawString(String.format("%s, %d kernel drops, journal %s, %d commands applied, %d rejected",
                                       BusHealth.busState(st.bus_state), st.kernel_drops,
                                       st.journal_state == monitor_status_t.JOURNAL_OK ? "ok"
                                       : st.journal_state == monitor_status_t.JOURNAL_FAILED ? "FAILED" : "off",
                                       st.commands_applied,
                                       st.commands_rejected_bad_mac + st.commands_rejected_expired
                                           + st.commands_rejected_malformed + st.commands_rejected_replayed
                                           + st.commands_rejected_unknown_operator), 260, 22);
    }

    private void drawRows(Graphics2D g, List<alarm_t> rows, long t) {
        g.setColor(Color.BLACK);
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 12));
        String[] head = {"alarm", "state", "value / threshold", "age", "text"};
        int[] col = {60, 270, 400, 540, 600};
        for (int c = 0; c < head.length; ++c) g.drawString(head[c], col[c], ROW0 - 10);
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 12));
        for (int i = 0; i < rows.size(); ++i) {
            alarm_t a = rows.get(i);
            int y = ROW0 + i * ROW_H;
            g.setColor(View.rgb(AlarmList.priorityColour(a)));
            g.fillRect(MARK_X, y, MARK, MARK);
            g.setColor(View.rgb(AlarmList.stateColour(a.state)));
            g.fillRect(MARK_X + MARK + 6, y, MARK, MARK);
            g.setColor(Color.BLACK);
            String[] cells = {AlarmList.name(a), AlarmList.state(a.state), AlarmList.valueText(a), AlarmList.age(a, t),
                              a.text};
            for (int c = 0; c < cells.length; ++c) g.drawString(cells[c], col[c], y + 14);
        }
    }
}
