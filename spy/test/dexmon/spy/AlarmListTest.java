package dexmon.spy;

import static org.junit.Assert.assertEquals;

import dexmon.alarm_t;
import java.util.ArrayList;
import java.util.List;
import org.junit.Test;

public class AlarmListTest {
    static alarm_t a(int code, int inst, String name, int sev, int state, long seq, long utime) {
        alarm_t m = new alarm_t();
        m.code = code;
        m.instance = inst;
        m.name = name;
        m.severity = (byte) sev;
        m.state = (byte) state;
        m.seq = seq;
        m.utime = utime;
        m.unit = "m";
        m.value = 0.2774;
        m.threshold = 0.3;
        m.text = "";
        m.operator_id = "";
        return m;
    }

    static List<String> names(AlarmList l) {
        List<String> out = new ArrayList<>();
        for (alarm_t m : l.standing()) out.add(AlarmList.name(m) + " " + AlarmList.state(m.state));
        return out;
    }

    @Test
    public void test_alarm_list_order() {
        AlarmList l = new AlarmList();
        l.add(a(1, 1, "DEXTERITY_LOW", 2, alarm_t.STATE_ACKED, 1, 100));
        l.add(a(2, 4, "TORQUE_BOUND_EXHAUSTED", 2, alarm_t.STATE_UNACKED, 2, 90));
        l.add(a(1, 2, "DEXTERITY_LOW", 3, alarm_t.STATE_ACKED, 3, 300));
        l.add(a(8, -1, "DEPTH_RATING", 3, alarm_t.STATE_UNACKED, 4, 200));
        l.add(a(9, -1, "NEAR_SINGULAR", 1, alarm_t.STATE_UNACKED, 5, 50));
        l.add(a(2, 5, "TORQUE_BOUND_EXHAUSTED", 2, alarm_t.STATE_SHELVED, 6, 400));
        l.add(a(3, 3, "SENSOR_STALE", 2, alarm_t.STATE_NORMAL, 7, 500));
        l.add(a(2, 6, "TORQUE_BOUND_EXHAUSTED", 2, alarm_t.STATE_RTN_UNACKED, 8, 20));
        assertEquals(java.util.Arrays.asList("DEPTH_RATING UNACKED", "DEXTERITY_LOW #2 ACKED",
                                             "TORQUE_BOUND_EXHAUSTED #4 UNACKED", "TORQUE_BOUND_EXHAUSTED #6 RTN_UNACKED",
                                             "DEXTERITY_LOW #1 ACKED", "TORQUE_BOUND_EXHAUSTED #5 SHELVED",
                                             "NEAR_SINGULAR UNACKED"),
                     names(l));
    }

    @Test
    public void test_alarm_list_newest_change_wins() {
        AlarmList l = new AlarmList();
        l.add(a(1, 1, "DEXTERITY_LOW", 2, alarm_t.STATE_UNACKED, 10, 100));
        l.add(a(1, 1, "DEXTERITY_LOW", 2, alarm_t.STATE_ACKED, 11, 200));
        l.add(a(1, 1, "DEXTERITY_LOW", 2, alarm_t.STATE_UNACKED, 10, 300)); // a late repeat of seq 10
        assertEquals(java.util.Arrays.asList("DEXTERITY_LOW #1 ACKED"), names(l));
        l.add(a(1, 1, "DEXTERITY_LOW", 2, alarm_t.STATE_NORMAL, 12, 400));
        assertEquals(0, l.standing().size());
    }

    @Test
    public void test_alarm_list_colours_and_text() {
        assertEquals(Palette.CRITICAL, AlarmList.priorityColour(a(8, -1, "D", 3, 1, 1, 0)));
        assertEquals(Palette.WARNING, AlarmList.priorityColour(a(1, 1, "D", 2, 2, 1, 0)));
        assertEquals(Palette.ADVISORY, AlarmList.priorityColour(a(9, -1, "N", 1, 1, 1, 0)));
        assertEquals(Palette.SUPPRESSED, AlarmList.priorityColour(a(8, -1, "D", 3, alarm_t.STATE_SHELVED, 1, 0)));
        assertEquals(Palette.UNACKED, AlarmList.stateColour(alarm_t.STATE_UNACKED));
        assertEquals(Palette.ACKED, AlarmList.stateColour(alarm_t.STATE_ACKED));
        alarm_t m = a(1, 1, "DEXTERITY_LOW", 2, 1, 1, 1000000);
        assertEquals("0.2774 / 0.3 m", AlarmList.valueText(m));
        assertEquals("41 s", AlarmList.age(m, 42000000));
        assertEquals("3 min", AlarmList.age(m, 181000000 + 1000000));
        assertEquals("DEXTERITY_LOW #1", AlarmList.name(m));
    }

    @Test
    public void test_bus_health_colours() {
        dexmon.monitor_status_t s = new dexmon.monitor_status_t();
        s.num_ids = 3;
        s.frames_ok = new long[] {10, 10, 0};
        s.frames_ok_some_lost = new long[] {0, 1, 0};
        s.frames_lost = new long[] {0, 2, 0};
        s.frames_repeated = new long[3];
        s.frames_wrong_crc = new long[] {0, 0, 1};
        s.frames_invalid = new long[3];
        assertEquals(Palette.OK, BusHealth.idColour(s, 0));
        assertEquals(Palette.WARNING, BusHealth.idColour(s, 1));
        assertEquals(Palette.CRITICAL, BusHealth.idColour(s, 2));
        assertEquals(3, BusHealth.bad(s, 1) + BusHealth.bad(s, 2));
        assertEquals(Palette.CRITICAL, BusHealth.busColour(dexmon.monitor_status_t.BUS_OFF));
        assertEquals("PRE-OPERATIONAL", BusHealth.nmt(127));
        assertEquals(Palette.CRITICAL, BusHealth.nodeColour(5, true));
        assertEquals("heartbeat 0.4 s ago", BusHealth.heartbeatAge(0.375));
        assertEquals("no heartbeat yet", BusHealth.heartbeatAge(-1));
    }

    // (bus_state, text, colour): ERROR ACTIVE is CAN's healthy state, the rest are faults.
    static final Object[][] BUS_STATES = {
        {dexmon.monitor_status_t.BUS_ERROR_ACTIVE, "bus OK (error active)", Palette.OK},
        {dexmon.monitor_status_t.BUS_ERROR_WARNING, "bus ERROR WARNING", Palette.WARNING},
        {dexmon.monitor_status_t.BUS_ERROR_PASSIVE, "bus ERROR PASSIVE", Palette.CRITICAL},
        {dexmon.monitor_status_t.BUS_OFF, "BUS OFF", Palette.CRITICAL},
        {dexmon.monitor_status_t.BUS_UNKNOWN, "bus state UNKNOWN", Palette.UNKNOWN},
        {(byte) 9, "bus state 9", Palette.CRITICAL},
    };

    @Test
    public void test_bus_health_states() {
        for (Object[] c : BUS_STATES) {
            int s = ((Number) c[0]).intValue();
            assertEquals(c[1], BusHealth.busState(s));
            assertEquals(java.util.Arrays.toString(c), (int) c[2], BusHealth.busColour(s));
        }
    }
}
