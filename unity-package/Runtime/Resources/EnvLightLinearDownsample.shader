// The linear-light downscale of GpuFrameDownscaler (plan and reasons: Runtime/Core/Processing/DownscalePlan.cs).
// Loaded with Resources.Load, so it is in every player build. Graphics.Blit binds the source to _MainTex.
// Not tested without an editor: tests/unity/stubtests/LinearDownsampleModel.cs is the C# model of these two
// passes that the pipeline tests run; keep the two in step.
Shader "Hidden/EnvLight/LinearDownsample"
{
    Properties
    {
        _MainTex ("Source", 2D) = "black" {}
    }
    SubShader
    {
        Cull Off ZWrite Off ZTest Always

        // Pass 0: the first step of the pyramid. Each output pixel is the exact area average of its footprint in
        // the source (1 to 2 texels per axis, so at most 3x3 texels), each texel decoded from sRGB BEFORE it is
        // averaged unless the sampler already decoded it (_EnvLightDecodeSrgb 0). Output: linear light, for a
        // half-float target.
        Pass
        {
            CGPROGRAM
            #pragma vertex vert_img
            #pragma fragment frag
            #pragma target 3.0
            #include "UnityCG.cginc"

            sampler2D _MainTex;
            float4 _MainTex_TexelSize;     // 1/width, 1/height, width, height (set by Unity for the bound texture)
            float4 _EnvLightUvTransform;   // xy scale, zw offset: output uv -> source uv (a negative scale mirrors)
            float4 _EnvLightFootprint;     // xy: one output pixel's size in source texels
            float _EnvLightDecodeSrgb;     // 1: the sampled values are sRGB-encoded bytes

            float3 Decode(float3 c)
            {
                if (_EnvLightDecodeSrgb < 0.5) return c;
                return float3(GammaToLinearSpaceExact(c.r), GammaToLinearSpaceExact(c.g), GammaToLinearSpaceExact(c.b));
            }

            // Length of the overlap of [a, b) with the texel [t, t + 1).
            float Overlap(float a, float b, float t)
            {
                return max(0.0, min(b, t + 1.0) - max(a, t));
            }

            float4 frag(v2f_img i) : SV_Target
            {
                float2 size = _MainTex_TexelSize.zw;
                float2 centre = (i.uv * _EnvLightUvTransform.xy + _EnvLightUvTransform.zw) * size;
                float2 lo = centre - 0.5 * _EnvLightFootprint.xy;
                float2 hi = centre + 0.5 * _EnvLightFootprint.xy;
                float2 first = floor(lo);
                float3 sum = float3(0.0, 0.0, 0.0);
                for (int y = 0; y < 3; y++)
                {
                    float ty = first.y + y;
                    float wy = Overlap(lo.y, hi.y, ty);
                    for (int x = 0; x < 3; x++)
                    {
                        float tx = first.x + x;
                        float w = Overlap(lo.x, hi.x, tx) * wy;
                        // Texel centres only (exact texels whatever the filter mode), clamped to the texture.
                        float2 texel = clamp(float2(tx, ty), float2(0.0, 0.0), size - 1.0);
                        float3 c = tex2Dlod(_MainTex, float4((texel + 0.5) * _MainTex_TexelSize.xy, 0.0, 0.0)).rgb;
                        sum += w * Decode(c);
                    }
                }
                return float4(sum / (_EnvLightFootprint.x * _EnvLightFootprint.y), 1.0);
            }
            ENDCG
        }

        // Pass 1: the last step. Samples the linear half-float level bilinearly (an exact halving makes the tap a
        // 2x2 box; a 1:1 copy reads each texel) and encodes to sRGB for an 8-bit UNorm target, in both colour spaces.
        Pass
        {
            CGPROGRAM
            #pragma vertex vert_img
            #pragma fragment frag
            #include "UnityCG.cginc"

            sampler2D _MainTex;

            float4 frag(v2f_img i) : SV_Target
            {
                float3 c = saturate(tex2D(_MainTex, i.uv).rgb);
                return float4(LinearToGammaSpaceExact(c.r), LinearToGammaSpaceExact(c.g), LinearToGammaSpaceExact(c.b), 1.0);
            }
            ENDCG
        }
    }
    Fallback Off
}
