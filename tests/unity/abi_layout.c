/* Prints the sizes and field offsets of the envlight C structs, as the C compiler lays them out
 * from include/envlight.h. tests/unity/run.sh feeds this to NativeLayoutTests, which compares
 * them with Marshal.SizeOf/OffsetOf of the C# mirrors (EnvLight.Core/Native/NativeTypes.cs). */
#include <stddef.h>
#include <stdio.h>
#include "envlight.h"

#define S(T) printf("%s %zu\n", #T, sizeof(T))
#define F(T, f) printf("%s.%s %zu\n", #T, #f, offsetof(T, f))

int main(void) {
    S(envlight_config);
    F(envlight_config, struct_size); F(envlight_config, method); F(envlight_config, model_path); F(envlight_config, runtime_path);
    F(envlight_config, intra_op_threads); F(envlight_config, hfov_deg); F(envlight_config, smoothing_half_life_s);
    F(envlight_config, dering); F(envlight_config, fallback_to_classical);
    F(envlight_config, hysteresis_enter); F(envlight_config, hysteresis_exit); F(envlight_config, world_probe);
    F(envlight_config, runtime_search_system); F(envlight_config, reserved0); F(envlight_config, cnn_every_frame);
    S(envlight_frame);
    F(envlight_frame, struct_size); F(envlight_frame, data); F(envlight_frame, data_len); F(envlight_frame, width); F(envlight_frame, height);
    F(envlight_frame, stride_bytes); F(envlight_frame, format); F(envlight_frame, origin); F(envlight_frame, encoding);
    F(envlight_frame, exposure);
    S(envlight_result);
    F(envlight_result, struct_size); F(envlight_result, sh_camera); F(envlight_result, sh_world); F(envlight_result, light_direction);
    F(envlight_result, light_color); F(envlight_result, ambient_world); F(envlight_result, used_fallback);
    F(envlight_result, coverage); F(envlight_result, frames_fused); F(envlight_result, cnn_ran);
    return 0;
}
