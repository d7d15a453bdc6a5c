// dxm_probe: an LD_PRELOAD observer for dexmond (soak, saturation, bench): counts heap calls
// and records what dexmond publishes on STATUS / ALARM, without changing what it publishes.
//
// Usage: DXM_PROBE_OUT=FILE LD_PRELOAD=$(OUT)/lib/libdxm_probe.so dexmond ...
//
// Interposes malloc, calloc, realloc, memalign, aligned_alloc, posix_memalign, valloc,
// pvalloc, free (forwarding to glibc's __libc_* entry points; operator new reaches malloc
// through the PLT, so C++ allocations are counted too) and lcm_publish (forwarding through
// dlsym(RTLD_NEXT)). The probe's own work (decoding, formatting) is excluded from the counts.
// Every STATUS publish appends one line to FILE, every ALARM publish one line, and the end
// of the process one line (lines are written with write(2), one call a line):
//
//   status mono_ns=N utime=N frames_total=N evaluations=N sample_sets=N partial=N
//          kernel_drops=N malformed=N unknown_id=N bus_errors=N ok=N ok_some_lost=N lost=N
//          repeated=N wrong_crc=N invalid=N lat_p50_us=X lat_p99_us=X lat_max_us=X
//          eval_p50_us=X allocs=N frees=N alloc_bytes=N dex_pub=N js_pub=N pub=N
//          rss_kb=N hwm_kb=N
//   alarm mono_ns=N utime=N seq=N code=N name=S instance=N severity=N state=N active=0|1
//          value=X threshold=X
//   exit mono_ns=N allocs=N frees=N alloc_bytes=N pub=N rss_kb=N hwm_kb=N
//
// (one line each; wrapped here). ok..invalid are summed over every CAN id. allocs counts
// every allocating call (malloc, calloc, realloc, the aligned ones), frees every free of a
// non-null pointer; alloc_bytes the bytes asked for. rss_kb/hwm_kb: VmRSS/VmHWM of
// /proc/self/status at that moment. mono_ns: CLOCK_MONOTONIC. Without DXM_PROBE_OUT the
// probe only counts. Diagnostics: DXM_PROBE_BT_AFTER_STATUS=K writes "bt bytes=N ..." and a
// backtrace (backtrace_symbols_fd) for each of the first 20 allocations after the K-th STATUS. No configuration beyond the environment; nothing here returns errors.
#pragma once
