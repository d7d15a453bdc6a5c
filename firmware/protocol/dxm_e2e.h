/* dxm_e2e: receiver side of the end-to-end check (after AUTOSAR E2E profile 1): one state
 * per CAN id, giving OK / OK_SOME_LOST / REPEATED / WRONG_CRC / INVALID per frame.
 *
 * Worked example, id 0x181 (JOINT_STATE 1 of dxm_frames.h, counter = byte 6 bits 0..3):
 *   181#00000400393023C9  first frame after init, counter 3     -> OK (lost 0)
 *   181#000004003930249A  counter 4                              -> OK
 *   181#000004003930249A  the same again                         -> REPEATED (drop)
 *   181#00000400393026A0  counter 6: counter 5 was dropped       -> OK_SOME_LOST, lost 1
 *   181#00000400393027BC  counter 7, CRC should be BD            -> WRONG_CRC (drop)
 *   181#0000040039302806  counter 8: 7 never accepted, so lost   -> OK_SOME_LOST, lost 1
 *   181#0000040039302F55  counter 15 with a matching CRC         -> INVALID (drop)
 *   181#00000400393029    dlc 7                                  -> INVALID (drop)
 *
 * Rules, in the order they are applied:
 *   1. dlc != 8                               -> INVALID   (state unchanged)
 *   2. byte 7 != dxm_frame_crc(frame)         -> WRONG_CRC (state unchanged)
 *   3. counter == 15                          -> INVALID   (state unchanged)
 *   4. first accepted frame since init        -> OK        (state := counter)
 *   5. delta = (counter - last + 15) mod 15:
 *        0 -> REPEATED (state unchanged), 1 -> OK, 2..14 -> OK_SOME_LOST with
 *        lost = delta - 1 (1..13); OK and OK_SOME_LOST set state := counter.
 * So after a dropped frame the next good one reports OK_SOME_LOST (lost 1) and the check
 * is in step again; the wrap 14 -> 0 is OK; a jump of 14 (e.g. 3 -> 2) is OK_SOME_LOST
 * with 13 lost, because a counter of 4 bits cannot tell it from one step back. A frame
 * dropped as WRONG_CRC/INVALID/REPEATED never moves the state. */
#ifndef DXM_E2E_H
#define DXM_E2E_H

#include <stdbool.h>
#include <stdint.h>

#include "dxm_frames.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    DXM_E2E_OK = 0,
    DXM_E2E_OK_SOME_LOST = 1,
    DXM_E2E_REPEATED = 2,
    DXM_E2E_WRONG_CRC = 3,
    DXM_E2E_INVALID = 4
} dxm_e2e_verdict_t;

/* Receiver state of one CAN id; zero-initialised (or dxm_e2e_init) means "nothing seen". */
typedef struct {
    uint8_t last_counter; /* counter of the last accepted frame */
    bool have_last;       /* false until the first accepted frame */
} dxm_e2e_rx_t;

void dxm_e2e_init(dxm_e2e_rx_t *rx);
/* Judge one frame of the id this state belongs to (the caller keeps one state per id).
 * lost (may be NULL) receives the number of frames lost before this one (0 unless
 * OK_SOME_LOST). NULL rx or frame gives DXM_E2E_INVALID. */
dxm_e2e_verdict_t dxm_e2e_check(dxm_e2e_rx_t *rx, const dxm_frame_t *frame, uint8_t *lost);
/* True for OK and OK_SOME_LOST: the frame's content may be used. */
bool dxm_e2e_accepted(dxm_e2e_verdict_t verdict);
/* "OK", "OK_SOME_LOST", "REPEATED", "WRONG_CRC", "INVALID" ("?" otherwise). */
const char *dxm_e2e_verdict_name(dxm_e2e_verdict_t verdict);

#ifdef __cplusplus
}
#endif
#endif /* DXM_E2E_H */
