# Sample sets an ideal receiver forms from a `candump -L` capture: the grouping rules of
# host/include/dexmon/state/sample_sets.hpp written again from doc/PROTOCOL.md, on the kernel rx
# times candump saw (the same skb timestamps dexmond gets). make saturate compares dexmond's
# STATUS sample_sets / sample_sets_partial with it: partial sets the traffic itself implies
# (frames of a period arriving after the next SYNC or the partial deadline) are not dexmond's.
# A set opens at SYNC (0x080) and closes full at its 6th JOINT_STATE (0x181-0x186), partial at
# the next SYNC or SYNC + PA_US; with no SYNC for NS_US while JOINT_STATE arrives, sets group
# by arrival (a repeat of a joint or P_US/2 after the first closes one).
# usage: awk -v PA_US=750 -v NS_US=1500 -v P_US=500 -f sets_from_capture.awk CAPTURE
# prints: sets=N partial=N syncs=N arrival_sets=N
function ts_us(s,   a) { split(substr(s, 2, length(s) - 2), a, "."); return a[1] * 1000000 + substr(a[2] "000000", 1, 6) }
function close_set() { sets++; if (mask != 63) partial++; if (mode == "A") arrival++; open = 0 }
BEGIN { mode = "U"; open = 0; first_js = -1 }
$1 ~ /^\(/ {
  t = ts_us($1)
  split($3, f, "#")
  id = f[1]
  if (open && t >= t0 + PA_US) close_set()
  if (id == "080") {
    syncs++
    if (open) close_set()
    mode = "S"; last_sync = t; first_js = -1
    open = 1; t0 = t; mask = 0
    next
  }
  if (id < "181" || id > "186" || length(id) != 3) next
  bit = 2 ^ (substr(id, 3, 1) - 1)
  if (mode == "U" && first_js < 0) first_js = t
  if ((mode == "S" && t - last_sync > NS_US) || (mode == "U" && t - first_js > NS_US)) { mode = "A"; first_js = -1 }
  if (mode == "A") {
    if (open && (int(mask / bit) % 2 == 1 || t - t0 >= P_US / 2)) close_set()
    if (!open) { open = 1; t0 = t; mask = 0 }
  }
  if (!open) next
  if (int(mask / bit) % 2 == 0) mask += bit
  if (mask == 63) close_set()
}
END { if (open) close_set(); printf "sets=%d partial=%d syncs=%d arrival_sets=%d\n", sets, partial, syncs, arrival }
