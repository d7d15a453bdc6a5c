/* dxm_e2e: the receiver verdicts of doc/PROTOCOL.md "End-to-end protection"; see dxm_e2e.h. */
#include "dxm_e2e.h"

#include <string.h>

void dxm_e2e_init(dxm_e2e_rx_t *rx)
{
    if (rx) memset(rx, 0, sizeof *rx);
}

dxm_e2e_verdict_t dxm_e2e_check(dxm_e2e_rx_t *rx, const dxm_frame_t *frame, uint8_t *lost)
{
    if (lost) *lost = 0;
    if (!rx || !frame || frame->dlc != DXM_DLC_PROTECTED) return DXM_E2E_INVALID;
    if (frame->data[7] != dxm_frame_crc(frame)) return DXM_E2E_WRONG_CRC;
    uint8_t counter = dxm_frame_counter(frame);
    if (counter == DXM_COUNTER_INVALID) return DXM_E2E_INVALID;
    if (!rx->have_last) {
        rx->have_last = true;
        rx->last_counter = counter;
        return DXM_E2E_OK;
    }
    uint8_t delta = (uint8_t)((counter + 15u - rx->last_counter) % 15u);
    if (delta == 0) return DXM_E2E_REPEATED;
    rx->last_counter = counter;
    if (delta == 1) return DXM_E2E_OK;
    if (lost) *lost = (uint8_t)(delta - 1u);
    return DXM_E2E_OK_SOME_LOST;
}

bool dxm_e2e_accepted(dxm_e2e_verdict_t verdict) { return verdict == DXM_E2E_OK || verdict == DXM_E2E_OK_SOME_LOST; }

const char *dxm_e2e_verdict_name(dxm_e2e_verdict_t verdict)
{
    switch (verdict) {
    case DXM_E2E_OK: return "OK";
    case DXM_E2E_OK_SOME_LOST: return "OK_SOME_LOST";
    case DXM_E2E_REPEATED: return "REPEATED";
    case DXM_E2E_WRONG_CRC: return "WRONG_CRC";
    case DXM_E2E_INVALID: return "INVALID";
    default: return "?";
    }
}
