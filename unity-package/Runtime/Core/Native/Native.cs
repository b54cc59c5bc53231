// The P/Invoke layer: a 1:1 binding of include/envlight.h. No UnityEngine dependency, so the
// same source is compiled by mcs and tested under mono against the real libenvlight.so.
//
// Library name: "envlight" resolves to libenvlight.so (Linux/Android), envlight.dll (Windows),
// libenvlight.dylib/bundle (macOS). iOS links the crate's staticlib into the player, so the
// symbols are looked up in the executable ("__Internal").
//
// The raw externs mirror the C functions exactly; the checked wrappers below turn negative
// statuses into EnvLightException carrying envlight_last_error_message().
using System;
using System.Runtime.InteropServices;
using System.Text;

namespace EnvLight
{
    public static class Native
    {
#if UNITY_IOS && !UNITY_EDITOR
        public const string Library = "__Internal";
#else
        public const string Library = "envlight";
#endif
        public const int ShFloats = 27;
        /// <summary>ENVLIGHT_MIN_THREAD_STACK_BYTES: the least stack a thread calling the library may have (NativeTests checks the header's value).</summary>
        public const int MinThreadStackBytes = 256 * 1024;
        /// <summary>ENVLIGHT_RADIANCE_MAX_DIRECTIONS: the most directions one envlight_estimator_radiance call takes.</summary>
        public const int RadianceMaxDirections = 16777216;
        /// <summary>ENVLIGHT_CUBEMAP_MAX_FACE_SIZE: the largest face of envlight_estimator_cubemap.</summary>
        public const int CubemapMaxFaceSize = 256;
        /// <summary>ENVLIGHT_CUBEMAP_DEFAULT_FACE_SIZE: the library's suggested face size (6 levels).</summary>
        public const int CubemapDefaultFaceSize = 32;

        // ---- raw C functions (names, parameter order and types exactly as in envlight.h) ----

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr envlight_version();

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr envlight_last_error_message();

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr envlight_status_name(int status);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_estimate_sh(byte[] rgba, uint width, uint height, [Out] float[] out27);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_config_default(ref envlight_config config);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_estimator_new(ref envlight_config config, out EstimatorHandle estimator);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern unsafe int envlight_estimate(EstimatorHandle estimator, ref envlight_frame frame, float* orientationXyzw, double timestampS, ref envlight_result result);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_estimator_reset(EstimatorHandle estimator);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_estimator_uses_fallback(EstimatorHandle estimator, out uint usesFallback);

        /// <summary>Called by <see cref="EstimatorHandle.ReleaseHandle"/>; takes a raw pointer.</summary>
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_estimator_free(IntPtr estimator);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_estimator_radiance(EstimatorHandle estimator, float[] directionsXyz, UIntPtr count, [Out] float[] outRgb);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_cubemap_size(uint faceSize, uint mipCount, uint format, out UIntPtr outBytes);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_estimator_cubemap(EstimatorHandle estimator, uint faceSize, uint mipCount, uint format, [Out] byte[] output, UIntPtr outLen);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_sh_rotate(float[] in27, float[] quatXyzw, [Out] float[] out27);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_sh_to_unity(float[] in27, [Out] float[] out27);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_sh_from_unity(float[] in27, [Out] float[] out27);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_sh_irradiance(float[] sh27, float[] normal, [Out] float[] outRgb);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_sh_dering(float[] in27, [Out] float[] out27);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern int envlight_sh_dominant_light(float[] sh27, [Out] float[] direction3, [Out] float[] color3, [Out] float[] ambient27);

        // ---- helpers ----

        /// <summary>Decodes a NUL-terminated UTF-8 string owned by the library (never frees it).</summary>
        public static string Utf8(IntPtr p)
        {
            if (p == IntPtr.Zero) return null;
            int n = 0;
            while (Marshal.ReadByte(p, n) != 0) n++;
            var bytes = new byte[n];
            Marshal.Copy(p, bytes, 0, n);
            return Encoding.UTF8.GetString(bytes);
        }

        public static string Version { get { return Utf8(envlight_version()); } }

        /// <summary>The last error message of the calling thread ("" after a success).</summary>
        public static string LastErrorMessage { get { return Utf8(envlight_last_error_message()) ?? ""; } }

        public static string StatusName(int status) { return Utf8(envlight_status_name(status)); }

        /// <summary>Throws <see cref="EnvLightException"/> for a negative status; returns the status otherwise.</summary>
        public static EnvLightStatus Check(int status, string function)
        {
            if (status < 0) throw new EnvLightException((EnvLightStatus)status, StatusName(status), function, LastErrorMessage);
            return (EnvLightStatus)status;
        }

        static void Need(float[] a, int n, string name)
        {
            if (a == null) throw new ArgumentNullException(name);
            if (a.Length < n) throw new ArgumentException(name + " must hold at least " + n + " floats", name);
        }

        // ---- checked wrappers (throw EnvLightException on error) ----

        /// <summary>Rotates contract SH27 by q (camera-to-world): result(w) = f(q^-1 w).</summary>
        public static float[] ShRotate(float[] sh27, float[] quatXyzw)
        {
            Need(sh27, 27, "sh27"); Need(quatXyzw, 4, "quatXyzw");
            var o = new float[27];
            Check(envlight_sh_rotate(sh27, quatXyzw, o), "envlight_sh_rotate");
            return o;
        }

        /// <summary>Contract SH27 -> Unity SphericalHarmonicsL2 storage ([c*9+i]).</summary>
        public static float[] ShToUnity(float[] sh27)
        {
            Need(sh27, 27, "sh27");
            var o = new float[27];
            Check(envlight_sh_to_unity(sh27, o), "envlight_sh_to_unity");
            return o;
        }

        public static float[] ShFromUnity(float[] unity27)
        {
            Need(unity27, 27, "unity27");
            var o = new float[27];
            Check(envlight_sh_from_unity(unity27, o), "envlight_sh_from_unity");
            return o;
        }

        /// <summary>Irradiance E(n) of contract SH27 (divide by pi for a white Lambertian surface's radiance).</summary>
        public static float[] ShIrradiance(float[] sh27, float[] normal3)
        {
            Need(sh27, 27, "sh27"); Need(normal3, 3, "normal3");
            var o = new float[3];
            Check(envlight_sh_irradiance(sh27, normal3, o), "envlight_sh_irradiance");
            return o;
        }

        /// <summary>Bytes of the buffer envlight_estimator_cubemap fills (mipCount 0 = the full chain).</summary>
        public static int CubemapSize(int faceSize, int mipCount, EnvLightCubemapFormat format)
        {
            if (faceSize < 0 || mipCount < 0) throw new ArgumentOutOfRangeException(faceSize < 0 ? "faceSize" : "mipCount");
            UIntPtr bytes;
            Check(envlight_cubemap_size((uint)faceSize, (uint)mipCount, (uint)format, out bytes), "envlight_cubemap_size");
            return checked((int)bytes.ToUInt64());
        }

        /// <summary>Mip levels of a cube map of <paramref name="faceSize"/> when <paramref name="mipCount"/> is 0 (the full chain).</summary>
        public static int FullMipChain(int faceSize)
        {
            int levels = 1;
            while ((faceSize >> levels) > 0) levels++;
            return levels;
        }

        /// <summary>The first texel of <paramref name="face"/> (Unity's CubemapFace order) of level <paramref name="mip"/> in an envlight_estimator_cubemap buffer.</summary>
        public static int CubemapFaceOffset(int faceSize, int mip, int face)
        {
            int texels = 0;
            for (int m = 0; m < mip; m++) { int s = Math.Max(1, faceSize >> m); texels += 6 * s * s; }
            int sm = Math.Max(1, faceSize >> mip);
            return texels + face * sm * sm;
        }

        /// <summary>One-shot estimate with the process-wide default estimator: RGBA8 sRGB top-row-first, tightly packed.</summary>
        public static float[] EstimateSh(byte[] rgba, int width, int height, out EnvLightStatus status)
        {
            if (rgba == null) throw new ArgumentNullException("rgba");
            if (width <= 0 || height <= 0 || (long)width * height * 4 > rgba.Length)
                throw new ArgumentException("rgba must hold width*height*4 bytes", "rgba");
            var o = new float[27];
            status = Check(envlight_estimate_sh(rgba, (uint)width, (uint)height, o), "envlight_estimate_sh");
            return o;
        }
    }

    /// <summary>A negative envlight status, with the library's message for the failing call.</summary>
    public sealed class EnvLightException : Exception
    {
        public EnvLightStatus Status { get; private set; }
        public string StatusName { get; private set; }
        public string Function { get; private set; }
        public string NativeMessage { get; private set; }

        public EnvLightException(EnvLightStatus status, string statusName, string function, string nativeMessage)
            : base(string.Format("{0} failed: {1} ({2}){3}", function, statusName ?? status.ToString(), (int)status,
                string.IsNullOrEmpty(nativeMessage) ? "" : ": " + nativeMessage))
        {
            Status = status;
            StatusName = statusName;
            Function = function;
            NativeMessage = nativeMessage;
        }
    }
}
