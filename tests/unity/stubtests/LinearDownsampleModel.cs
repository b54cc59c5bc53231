// The C# model of unity-package/Runtime/Resources/EnvLightLinearDownsample.shader that the stand-in
// runs for Graphics.Blit(source, dest, material, pass) (the stand-in cannot run HLSL). A line-by-line
// transcription of the two passes; the shader itself is compiled and run only by Unity (untested here).
using System;
using EnvLight;
using NUnit.Framework;
using UnityEngine;

namespace EnvLight.StubTests
{
    internal static class LinearDownsampleModel
    {
        public const string ShaderName = "Hidden/EnvLight/LinearDownsample";
        static readonly int s_UvTransform = Shader.PropertyToID("_EnvLightUvTransform");
        static readonly int s_Footprint = Shader.PropertyToID("_EnvLightFootprint");
        static readonly int s_DecodeSrgb = Shader.PropertyToID("_EnvLightDecodeSrgb");

        /// <summary>Puts the shader where GpuFrameDownscaler loads it (Resources.Load).</summary>
        public static Shader Install(bool supported = true)
        {
            var shader = StubControl.CreateShader(ShaderName, Fragment, supported);
            StubControl.resources[GpuFrameDownscaler.ShaderResource] = shader;
            return shader;
        }

        static Vector4 Fragment(Material m, int pass, StubSampler source, Vector2 uv)
        {
            if (pass == 1)
            {
                var s = source.Sample(uv);
                return new Vector4(Encode(s.x), Encode(s.y), Encode(s.z), 1f);
            }
            Assert.AreEqual(0, pass, "the shader has two passes");
            var t = m.GetVector(s_UvTransform);
            var fp = m.GetVector(s_Footprint);
            bool decode = m.GetFloat(s_DecodeSrgb) > 0.5f;
            double cx = (uv.x * t.x + t.z) * source.width, cy = (uv.y * t.y + t.w) * source.height;
            double lox = cx - 0.5 * fp.x, hix = cx + 0.5 * fp.x, loy = cy - 0.5 * fp.y, hiy = cy + 0.5 * fp.y;
            double fx = Math.Floor(lox), fy = Math.Floor(loy);
            double r = 0, g = 0, b = 0;
            for (int y = 0; y < 3; y++)
            {
                double ty = fy + y, wy = Overlap(loy, hiy, ty);
                for (int x = 0; x < 3; x++)
                {
                    double tx = fx + x, w = Overlap(lox, hix, tx) * wy;
                    var c = source.Texel((int)tx, (int)ty);            // clamped to the texture, like the shader
                    r += w * (decode ? Mathf.GammaToLinearSpace(c.x) : c.x);
                    g += w * (decode ? Mathf.GammaToLinearSpace(c.y) : c.y);
                    b += w * (decode ? Mathf.GammaToLinearSpace(c.z) : c.z);
                }
            }
            double area = fp.x * fp.y;
            return new Vector4((float)(r / area), (float)(g / area), (float)(b / area), 1f);
        }

        static double Overlap(double a, double b, double t) { return Math.Max(0.0, Math.Min(b, t + 1.0) - Math.Max(a, t)); }

        static float Encode(float v) { return Mathf.LinearToGammaSpace(Mathf.Clamp01(v)); }
    }
}
