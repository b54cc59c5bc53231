// The header's initialiser macros compile warning-free as C++ (tests/abi/run.sh: -std=c++11
// -Wall -Wextra -Werror -pedantic) and give struct_size = sizeof, every other field zero.
#include "envlight.h"

int main() {
    envlight_config c = ENVLIGHT_CONFIG_INIT;
    envlight_frame f = ENVLIGHT_FRAME_INIT;
    envlight_result r = ENVLIGHT_RESULT_INIT;
    bool ok = c.struct_size == sizeof c && f.struct_size == sizeof f && r.struct_size == sizeof r &&
              c.method == 0 && c.model_path == nullptr && f.data == nullptr && f.exposure == 0.0f &&
              r.frames_fused == 0 && envlight_config_default(&c) == ENVLIGHT_OK && c.intra_op_threads == 1;
    return ok ? 0 : 1;
}
