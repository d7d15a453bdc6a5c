// lcm-spy plugin for dexterity_t: the I_mean gauge against DEXTERITY_LOW's bands, its trend,
// the ellipsoid in three projections with the 1-s reach, the torque bars, the oil, INVALID,
// the age of the newest message and STALE.
package dexmon.spy;

import dexmon.dexterity_t;
import java.awt.event.ActionEvent;
import java.io.IOException;
import javax.swing.AbstractAction;
import javax.swing.Action;
import javax.swing.JDesktopPane;
import lcm.spy.ChannelData;
import lcm.spy.SpyPlugin;

public class DexterityPlugin implements SpyPlugin {
    public boolean canHandle(long fingerprint) { return fingerprint == dexterity_t.LCM_FINGERPRINT; }

    public Action getAction(JDesktopPane jdp, ChannelData cd) {
        return new AbstractAction("dexmon: dexterity gauge and ellipsoid") {
            public void actionPerformed(ActionEvent e) {
                DexterityPanel p = new DexterityPanel();
                if (cd.last instanceof dexterity_t) p.update((dexterity_t) cd.last, cd.last_utime * 1000);
                View.subscribe(View.lcm(), cd.name, (lcm, channel, ins) -> {
                    try {
                        p.update(new dexterity_t(ins));
                    } catch (IOException ex) {
                        System.err.println("dexmon dexterity view: " + channel + ": " + ex.getMessage());
                    }
                });
                View.show(jdp, "dexterity: " + cd.name, p, 1000, 720);
            }
        };
    }
}
