using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight
{
    /// <summary>Between UnityEngine.Rendering.SphericalHarmonicsL2 and the packed Unity-form float[27] ([c*9+i] = sh[c, i]).</summary>
    public static class UnityShConversion
    {
        public static SphericalHarmonicsL2 ToSphericalHarmonics(float[] unity27)
        {
            ShPacking.CheckLengthPublic(unity27);
            var sh = new SphericalHarmonicsL2();
            for (int c = 0; c < 3; c++)
                for (int i = 0; i < 9; i++)
                    sh[c, i] = unity27[c * 9 + i];
            return sh;
        }

        public static float[] ToArray(SphericalHarmonicsL2 sh)
        {
            var a = new float[27];
            for (int c = 0; c < 3; c++)
                for (int i = 0; i < 9; i++)
                    a[c * 9 + i] = sh[c, i];
            return a;
        }

        public static Vector4 ToVector4(Float4 f) { return new Vector4(f.x, f.y, f.z, f.w); }

        static readonly int[] s_PropertyIds =
        {
            Shader.PropertyToID("unity_SHAr"), Shader.PropertyToID("unity_SHAg"), Shader.PropertyToID("unity_SHAb"),
            Shader.PropertyToID("unity_SHBr"), Shader.PropertyToID("unity_SHBg"), Shader.PropertyToID("unity_SHBb"),
            Shader.PropertyToID("unity_SHC"),
        };

        /// <summary>Writes the seven ShadeSH9 constants of Unity-form SH into a MaterialPropertyBlock.</summary>
        public static void SetShaderConstants(MaterialPropertyBlock block, float[] unity27)
        {
            var k = ShPacking.Pack(unity27);      // a struct: no allocation per update
            block.SetVector(s_PropertyIds[0], ToVector4(k.SHAr));
            block.SetVector(s_PropertyIds[1], ToVector4(k.SHAg));
            block.SetVector(s_PropertyIds[2], ToVector4(k.SHAb));
            block.SetVector(s_PropertyIds[3], ToVector4(k.SHBr));
            block.SetVector(s_PropertyIds[4], ToVector4(k.SHBg));
            block.SetVector(s_PropertyIds[5], ToVector4(k.SHBb));
            block.SetVector(s_PropertyIds[6], ToVector4(k.SHC));
        }

        /// <summary>Writes Unity-form SH into an existing SphericalHarmonicsL2 (no intermediate array).</summary>
        public static void Fill(ref SphericalHarmonicsL2 sh, float[] unity27)
        {
            ShPacking.CheckLengthPublic(unity27);
            for (int c = 0; c < 3; c++)
                for (int i = 0; i < 9; i++)
                    sh[c, i] = unity27[c * 9 + i];
        }
    }
}
