/* Reproducer (found reading the generated decoder after LeakSanitizer flagged its leak in
 * test_lcm_types under SAN=1): crafted dexmon_alarm_ack_t packets against lcm-gen's decoder,
 * which dexmond's ALARM_ACK subscription uses (host/src/publish/lcm_publisher.cpp).
 *   leak:         operator_name's length field claims 0x10000000 bytes and nothing follows.
 *                 __string_decode_array (lcm_coretypes.h) mallocs the claimed length before
 *                 checking it, the decode fails, and the handler stub returns without
 *                 dexmon_alarm_ack_t_decode_cleanup: 256 MiB of address space per packet.
 *   unterminated: operator_name = 3 bytes "abc" without its NUL: the decode succeeds, and
 *                 LcmPublisher::on_ack's snprintf("%s", m->operator_name) reads past the
 *                 3-byte heap block (AddressSanitizer: heap-buffer-overflow READ).
 * Build and run:
 *   gcc -fsanitize=address -g -Ibuild/lcm/c fuzz/findings/lcm_ack_truncated.c \
 *       build/lcm/c/dexmon_alarm_ack_t.c -llcm -o /tmp/lcm_ack
 *   /tmp/lcm_ack leak; /tmp/lcm_ack unterminated */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "dexmon_alarm_ack_t.h"

int main(int argc, char** argv)
{
    const int unterminated = argc > 1 && strcmp(argv[1], "unterminated") == 0;
    dexmon_alarm_ack_t zero;
    memset(&zero, 0, sizeof zero);
    zero.operator_name = (char*)"";
    zero.comment = (char*)"";
    uint8_t pkt[64];
    int n = dexmon_alarm_ack_t_encode(pkt, 0, sizeof pkt, &zero); /* fingerprint .. instance, "", "" */
    const int head = 8 + 8 + 4 + 4;                               /* fingerprint, utime, code, instance */
    if (!unterminated) {
        const uint8_t len[4] = {0x10, 0x00, 0x00, 0x00};          /* big-endian 0x10000000 */
        memcpy(pkt + head, len, 4);
        n = head + 4;
    } else {
        const uint8_t s[] = {0, 0, 0, 3, 'a', 'b', 'c', 0, 0, 0, 1, 0}; /* "abc" unterminated, "" */
        memcpy(pkt + head, s, sizeof s);
        n = head + (int)sizeof s;
    }
    /* What dexmon_alarm_ack_t_handler_stub (build/lcm/c/dexmon_alarm_ack_t.c) does: */
    dexmon_alarm_ack_t p;
    memset(&p, 0, sizeof p);
    int status = dexmon_alarm_ack_t_decode(pkt, 0, n, &p);
    if (status < 0) {
        fprintf(stderr, "error %d decoding dexmon_alarm_ack_t!!!\n", status); /* and returns */
        return 0;
    }
    /* What LcmPublisher::on_ack then does with it: */
    char name[64];
    snprintf(name, sizeof name, "%s", p.operator_name ? p.operator_name : "");
    printf("decoded, operator_name '%s'\n", name);
    dexmon_alarm_ack_t_decode_cleanup(&p);
    return 0;
}
