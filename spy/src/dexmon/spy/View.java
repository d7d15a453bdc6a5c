// What the three plugins share: lcm-spy's own LCM URL (its --lcm-url / -l argument), a
// subscription of the plugin's channels on a private LCM of that URL, and the frame lcm-spy
// gives a plugin (a JDesktopPane in a window named after the channel) filled with one panel
// that repaints 10 times a second (its own clock: a view ages with nothing received); the
// STALE veil and the age line the three views draw.
package dexmon.spy;

import java.awt.Color;
import java.awt.BasicStroke;
import java.awt.Dimension;
import java.awt.Font;
import java.awt.Graphics2D;
import java.awt.Window;
import java.io.IOException;
import javax.swing.JComponent;
import javax.swing.JDesktopPane;
import javax.swing.JInternalFrame;
import javax.swing.SwingUtilities;
import javax.swing.Timer;
import lcm.lcm.LCM;
import lcm.lcm.LCMSubscriber;

final class View {
    private View() {}

    // The URL lcm-spy was started with (`--lcm-url=U`, `--lcm-url U`, `-l U`), null for LCM's
    // default ($LCM_DEFAULT_URL). Read from the JVM's command line: lcm-spy keeps its LCM private.
    static String spyUrl(String commandLine) {
        if (commandLine == null) return null;
        String[] a = commandLine.trim().split("\\s+");
        for (int i = 0; i < a.length; ++i) {
            if (a[i].startsWith("--lcm-url=")) return a[i].substring("--lcm-url=".length());
            if ((a[i].equals("--lcm-url") || a[i].equals("-l")) && i + 1 < a.length) return a[i + 1];
        }
        return null;
    }

    static LCM lcm() {
        String url = spyUrl(System.getProperty("sun.java.command"));
        try {
            return url == null ? new LCM() : new LCM(url);
        } catch (IOException e) {
            throw new IllegalStateException("dexmon spy plugin: cannot open LCM " + url + ": " + e.getMessage());
        }
    }

    static void subscribe(LCM lcm, String channel, LCMSubscriber s) {
        lcm.subscribe("^" + java.util.regex.Pattern.quote(channel) + "$", s);
    }

    // The channel's prefix: "DEXMON_" of "DEXMON_ALARM".
    static String prefix(String channel, String suffix) {
        return channel.endsWith(suffix) ? channel.substring(0, channel.length() - suffix.length()) : "";
    }

    static void show(JDesktopPane jdp, String title, JComponent panel, int w, int h) {
        JInternalFrame f = new JInternalFrame(title, true, false, true, true);
        panel.setBackground(Color.WHITE);
        panel.setOpaque(true);
        f.setContentPane(panel);
        f.setSize(w, h);
        f.setVisible(true);
        jdp.add(f);
        try {
            f.setMaximum(true);
        } catch (java.beans.PropertyVetoException ignored) {
            // the frame keeps its size
        }
        Window win = SwingUtilities.getWindowAncestor(jdp);
        if (win != null) win.setSize(new Dimension(w + 20, h + 50));
        new Timer(100, e -> panel.repaint()).start();
    }

    static Color rgb(int c) { return new Color(c); }

    static final int BANNER_W = 470, BANNER_H = 96;

    // The STALE state over a whole panel, distinct from INVALID's purple veil: the data stays
    // readable under a grey veil, a grey border, and a grey banner at the bottom right with the
    // word and what is old (up to two lines). The caller draws its lamp in Palette.STALE after.
    static void drawStale(Graphics2D g, JComponent p, String word, String... detail) {
        int w = p.getWidth(), h = p.getHeight();
        g.setColor(new Color(0x70, 0x70, 0x70, 110));
        g.fillRect(0, 0, w, h);
        g.setColor(rgb(Palette.STALE));
        g.setStroke(new BasicStroke(6));
        g.drawRect(3, 3, w - 7, h - 7);
        g.setStroke(new BasicStroke(1));
        int x = Math.max(10, w - BANNER_W - 20), y = Math.max(60, h - BANNER_H - 20);
        g.fillRect(x, y, BANNER_W, BANNER_H);
        g.setColor(Color.WHITE);
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 40));
        g.drawString(word, x + 14, y + 44);
        g.setFont(new Font(Font.SANS_SERIF, Font.BOLD, 13));
        for (int i = 0; i < detail.length && i < 2; ++i) g.drawString(detail[i], x + 14, y + 66 + 18 * i);
    }

    // The age line: "DEXTERITY 0.0 s old (STALE past 0.5 s)".
    static void drawAge(Graphics2D g, Freshness.Age a, int x, int y) {
        g.setColor(a.stale() ? rgb(Palette.STALE) : Color.DARK_GRAY);
        g.setFont(new Font(Font.SANS_SERIF, Font.PLAIN, 11));
        g.drawString(a.text(), x, y);
    }
}
