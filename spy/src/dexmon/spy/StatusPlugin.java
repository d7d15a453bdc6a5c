// lcm-spy plugin for monitor_status_t: frames per CAN id by E2E verdict, kernel drops, bus
// state, the nodes' NMT states, latency; the age of the newest STATUS and STALE.
package dexmon.spy;

import dexmon.monitor_status_t;
import java.awt.event.ActionEvent;
import java.io.IOException;
import javax.swing.AbstractAction;
import javax.swing.Action;
import javax.swing.JDesktopPane;
import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;

public class StatusPlugin implements SpyPlugin {
    public boolean canHandle(long fingerprint) { return fingerprint == monitor_status_t.LCM_FINGERPRINT; }

    public Action getAction(JDesktopPane jdp, ChannelData cd) {
        return new AbstractAction("dexmon: bus health") {
            public void actionPerformed(ActionEvent e) {
                StatusPanel p = new StatusPanel();
                if (cd.last instanceof monitor_status_t) p.update((monitor_status_t) cd.last, cd.last_utime * 1000);
                View.subscribe(View.lcm(), cd.name, (lcm, channel, ins) -> {
                    try {
                        p.update(new monitor_status_t(ins));
                    } catch (IOException ex) {
                        System.err.println("dexmon bus view: " + channel + ": " + ex.getMessage());
                    }
                });
                View.show(jdp, "bus health: " + cd.name, p, 1000, 640);
            }
        };
    }
}
