// The standing-alarm view (AlarmPlugin). Each row starts with two 18-px squares the Xvfb test
// reads: the priority colour, then the state colour (AlarmList).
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
    private final AlarmList list = new AlarmList();
    private long now;
    private monitor_status_t status;

    synchronized void add(alarm_t a) {
        list.add(a);
        now = Math.max(now, a.utime);
    }

    synchronized void status(monitor_status_t s) {
        status = s;
        now = Math.max(now, s.utime);
    }

    @Override
    protected void paintComponent(Graphics g0) {
        super.paintComponent(g0);
        Graphics2D g = (Graphics2D) g0;
        List<alarm_t> rows;
        monitor_status_t st;
        long t;
        synchronized (this) {
            rows = list.standing();
            st = status;
            t = now;
        }
        g.setColor(Color.BLACK);
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 16));
        g.drawString(rows.size() + " standing alarm" + (rows.size() == 1 ? "" : "s"), 10, 22);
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
