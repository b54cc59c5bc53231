/* Prints the embedded CNN's SH27 for fixed frames (one coefficient per line, %.9g), so that two
 * builds of the library (tests/c/qemu_arm64.sh: aarch64 under qemu against x86-64) can be compared
 * number by number. Exit status 0 only when every estimate was the CNN's (ENVLIGHT_OK).
 *
 * usage: cnn_sh > sh.txt
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "envlight.h"

#define W 256
#define H 192

int main(void) {
    static uint8_t px[W * H * 4];
    int bad = 0;
    for (int frame = 0; frame < 3; frame++) {
        for (int i = 0; i < W * H; i++) {
            int x = i % W, y = i / W;
            uint8_t *p = px + 4 * i;
            p[0] = (uint8_t)(frame == 0 ? x : (x * 7 + y * 3 + frame * 50) % 256);
            p[1] = (uint8_t)(frame == 1 ? 255 - y : (y * 5) % 256);
            p[2] = (uint8_t)(frame == 2 && x > W / 2 && y < H / 3 ? 255 : 90);
            p[3] = 255;
        }
        float sh[27];
        int32_t st = envlight_estimate_sh(px, W, H, sh);
        if (st != ENVLIGHT_OK) {
            fprintf(stderr, "frame %d: %s (%s)\n", frame, envlight_status_name(st), envlight_last_error_message());
            bad = 1;
            continue;
        }
        for (int i = 0; i < 27; i++) printf("%d %d %.9g\n", frame, i, sh[i]);
    }
    return bad;
}
