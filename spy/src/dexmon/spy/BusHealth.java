// The bus at a glance from a monitor_status_t: per CAN id the frames by E2E verdict and a
// health colour, the bus state, the nodes' NMT states.
package dexmon.spy;

import dexmon.monitor_status_t;

public final class BusHealth {
    private BusHealth() {}

    // CAN's fault confinement states as the operator reads them: ERROR ACTIVE is the normal one
    // (green), the others are faults (warning amber, passive and off red).
    static final String[] BUS = {"bus OK (error active)", "bus ERROR WARNING", "bus ERROR PASSIVE", "BUS OFF",
                                 "bus state UNKNOWN"};

    public static String busState(int s) { return s >= 0 && s < BUS.length ? BUS[s] : "bus state " + s; }

    public static int busColour(int s) {
        return s == monitor_status_t.BUS_ERROR_ACTIVE ? Palette.OK
            : s == monitor_status_t.BUS_ERROR_WARNING ? Palette.WARNING
            : s == monitor_status_t.BUS_UNKNOWN ? Palette.UNKNOWN : Palette.CRITICAL;
    }

    // Frames of id i that were dropped (repeated, wrong CRC, invalid) or lost.
    public static long bad(monitor_status_t m, int i) {
        return m.frames_lost[i] + m.frames_repeated[i] + m.frames_wrong_crc[i] + m.frames_invalid[i];
    }

    // Green while every frame of the id passed, amber when some were lost but none corrupt,
    // red with any wrong CRC or invalid frame, grey when none was seen.
    public static int idColour(monitor_status_t m, int i) {
        long ok = m.frames_ok[i] + m.frames_ok_some_lost[i];
        if (m.frames_wrong_crc[i] + m.frames_invalid[i] > 0) return Palette.CRITICAL;
        if (bad(m, i) > 0 || m.frames_ok_some_lost[i] > 0) return Palette.WARNING;
        return ok > 0 ? Palette.OK : Palette.UNKNOWN;
    }

    public static String nmt(int s) {
        switch (s) {
        case 0: return "BOOT";
        case 4: return "STOPPED";
        case 5: return "OPERATIONAL";
        case 127: return "PRE-OPERATIONAL";
        case -1: return "never seen";
        default: return "NMT " + s;
        }
    }

    // "heartbeat 0.4 s ago", or "no heartbeat yet" (age -1: none since dexmond's start).
    public static String heartbeatAge(double ageS) {
        return ageS < 0 ? "no heartbeat yet" : String.format("heartbeat %.1f s ago", ageS);
    }

    public static int nodeColour(int nmtState, boolean lost) {
        if (lost) return Palette.CRITICAL;
        return nmtState == 5 ? Palette.OK : nmtState == -1 ? Palette.UNKNOWN : Palette.WARNING;
    }
}
