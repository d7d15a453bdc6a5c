// The operator view's colours, as packed RGB (0xRRGGBB) so the models stay free of AWT and
// the Xvfb test can look for them in a screenshot (tests/py/test_spy_plugins.py).
package dexmon.spy;

public final class Palette {
    private Palette() {}

    public static final int OK = 0x00B050;        // I_mean above the warning band
    public static final int WARNING = 0xFFA000;   // ISA-18.2 warning / medium priority: amber
    public static final int CRITICAL = 0xE00000;  // critical / high priority: red
    public static final int ADVISORY = 0x00A0E0;  // advisory / low priority: blue
    public static final int INVALID = 0x8000A0;   // the output is not valid: purple, never a band colour
    public static final int UNKNOWN = 0x808080;   // nothing received yet, or no band configured
    public static final int STALE = 0x707070;     // the view's data is old (Freshness): grey, never a band colour
    public static final int SHELVED = 0x40C0C0;   // state markers: shelved
    public static final int SUPPRESSED = 0xB0B0B0;
    public static final int OUT_OF_SERVICE = 0x606060;
    public static final int UNACKED = 0xFF00FF;   // state marker of an unacknowledged alarm
    public static final int ACKED = 0x004080;
    public static final int RTN_UNACKED = 0xA0A000;
    public static final int LATCHED = 0x8040C0;
}
