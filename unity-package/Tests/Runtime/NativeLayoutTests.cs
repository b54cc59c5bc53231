// The C# mirrors of the C structs must have exactly the C layout. tests/unity/run.sh compiles
// tests/unity/abi_layout.c against include/envlight.h and points ENVLIGHT_ABI_LAYOUT at its output
// ("name size" / "struct.field offset" lines). Inside Unity (no C compiler) the test is ignored.
using System;
using System.IO;
using System.Runtime.InteropServices;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class NativeLayoutTests
    {
        [Test]
        public void StructLayoutsMatchTheCHeader()
        {
            var path = TestUtil.EnvOrIgnore("ENVLIGHT_ABI_LAYOUT", "run tests/unity/run.sh to check the ABI");
            var types = new[] { typeof(envlight_config), typeof(envlight_frame), typeof(envlight_result) };
            int checkedCount = 0;
            foreach (var line in File.ReadAllLines(path))
            {
                var parts = line.Trim().Split(' ');
                if (parts.Length != 2) continue;
                long expected = long.Parse(parts[1]);
                var name = parts[0].Split('.');
                var t = Array.Find(types, x => x.Name == name[0]);
                Assert.IsNotNull(t, "no C# mirror for " + name[0]);
                long actual = name.Length == 1 ? Marshal.SizeOf(t) : Marshal.OffsetOf(t, name[1]).ToInt64();
                Assert.AreEqual(expected, actual, parts[0]);
                checkedCount++;
            }
            Assert.AreEqual(3 + 15 + 10 + 10, checkedCount, "every struct and field was compared");
        }

        [Test]
        public void EveryStructBeginsWithItsSizeAndTheLibraryChecksIt()
        {
            // struct_size first; Sized() sets it to the mirror's size (the C header's ENVLIGHT_*_INIT).
            foreach (var t in new[] { typeof(envlight_config), typeof(envlight_frame), typeof(envlight_result) })
                Assert.AreEqual(0, Marshal.OffsetOf(t, "struct_size").ToInt64(), t.Name + ".struct_size");
            Assert.AreEqual((uint)Marshal.SizeOf(typeof(envlight_config)), envlight_config.Sized().struct_size);
            Assert.AreEqual((uint)Marshal.SizeOf(typeof(envlight_frame)), envlight_frame.Sized().struct_size);
            Assert.AreEqual((uint)Marshal.SizeOf(typeof(envlight_result)), envlight_result.Sized().struct_size);
            // A struct without its size is refused by the library, and nothing is written into it.
            var bare = default(envlight_config);
            Assert.AreEqual((int)EnvLightStatus.InvalidArgument, Native.envlight_config_default(ref bare));
            Assert.AreEqual(0u, bare.intra_op_threads, "nothing written");
            var cfg = envlight_config.Sized();
            Assert.AreEqual((int)EnvLightStatus.Ok, Native.envlight_config_default(ref cfg));
            Assert.AreEqual(1u, cfg.intra_op_threads, "defaults written");
            Assert.AreEqual(EnvLightAbi.SizeOf<envlight_config>(), cfg.struct_size, "struct_size is never written");
            // The library is of this mirror's major version and at least its minor version.
            var v = Native.Version.Split('.');
            Assert.AreEqual(EnvLightAbi.VersionMajor, int.Parse(v[0]), "major version of " + Native.Version);
            Assert.GreaterOrEqual(int.Parse(v[1]), EnvLightAbi.VersionMinor, "minor version of " + Native.Version);
        }
    }
}

namespace EnvLight.Tests
{
    using System.Collections.Generic;
    using System.Reflection;
    using System.Text.RegularExpressions;

    /// <summary>
    /// The binding is 1:1 with include/envlight.h: same functions, same constants. run.sh points
    /// ENVLIGHT_HEADER at the header; inside Unity the test is ignored.
    /// </summary>
    [TestFixture]
    public class NativeHeaderTests
    {
        static string Header()
        {
            var path = TestUtil.EnvOrIgnore("ENVLIGHT_HEADER", "run tests/unity/run.sh");
            return File.ReadAllText(path);
        }

        [Test]
        public void EveryHeaderFunctionIsBoundAndNothingElse()
        {
            var header = Header();
            var inHeader = new HashSet<string>();
            foreach (Match m in Regex.Matches(header, @"^[a-z_ 0-9]+[ *]+(envlight_[a-z_0-9]+)\(", RegexOptions.Multiline))
                inHeader.Add(m.Groups[1].Value);
            var bound = new HashSet<string>();
            foreach (var mi in typeof(Native).GetMethods(BindingFlags.Public | BindingFlags.Static))
                if (mi.GetCustomAttributes(typeof(DllImportAttribute), false).Length > 0) bound.Add(mi.Name);
            Assert.Greater(inHeader.Count, 10, "parsed the header's function declarations");
            foreach (var f in inHeader) Assert.IsTrue(bound.Contains(f), "not bound in Native: " + f);
            foreach (var f in bound) Assert.IsTrue(inHeader.Contains(f), "bound but not in the header: " + f);
        }

        [Test]
        public void EnumValuesMatchTheHeaderDefines()
        {
            var header = Header();
            var prefixes = new Dictionary<string, Type>
            {
                { "ENVLIGHT_ERR_", typeof(EnvLightStatus) }, { "ENVLIGHT_OK", typeof(EnvLightStatus) },
                { "ENVLIGHT_METHOD_", typeof(EnvLightMethod) }, { "ENVLIGHT_FORMAT_", typeof(EnvLightPixelFormat) },
                { "ENVLIGHT_ORIGIN_", typeof(EnvLightOrigin) }, { "ENVLIGHT_ENCODING_", typeof(EnvLightEncoding) },
                { "ENVLIGHT_CUBEMAP_", typeof(EnvLightCubemapFormat) },
            };
            var seen = new Dictionary<Type, int>();
            foreach (Match m in Regex.Matches(header, @"^#define (ENVLIGHT_[A-Z0-9_]+) (-?\d+)\s*$", RegexOptions.Multiline))
            {
                string name = m.Groups[1].Value;
                long value = long.Parse(m.Groups[2].Value);
                if (name == "ENVLIGHT_SH_FLOATS") { Assert.AreEqual(Native.ShFloats, value); continue; }
                if (name == "ENVLIGHT_RADIANCE_MAX_DIRECTIONS") { Assert.AreEqual(Native.RadianceMaxDirections, value, name); continue; }
                if (name == "ENVLIGHT_CUBEMAP_MAX_FACE_SIZE") { Assert.AreEqual(Native.CubemapMaxFaceSize, value, name); continue; }
                if (name == "ENVLIGHT_CUBEMAP_DEFAULT_FACE_SIZE") { Assert.AreEqual(Native.CubemapDefaultFaceSize, value, name); continue; }
                if (name == "ENVLIGHT_VERSION_MAJOR") { Assert.AreEqual(EnvLightAbi.VersionMajor, value, name); continue; }
                if (name == "ENVLIGHT_VERSION_MINOR") { Assert.AreEqual(EnvLightAbi.VersionMinor, value, name); continue; }
                if (name == "ENVLIGHT_VERSION_PATCH") { Assert.AreEqual(EnvLightAbi.VersionPatch, value, name); continue; }
                Type t = null; string rest = null;
                foreach (var kv in prefixes)
                {
                    if (!name.StartsWith(kv.Key)) continue;
                    t = kv.Value;
                    rest = kv.Key == "ENVLIGHT_OK" ? name.Substring("ENVLIGHT_".Length) : name.Substring(kv.Key.Length);
                    break;
                }
                Assert.IsNotNull(t, "unmapped constant " + name);
                string pascal = "";
                foreach (var part in rest.Split('_')) pascal += part.Substring(0, 1) + part.Substring(1).ToLowerInvariant();
                Assert.IsTrue(Enum.IsDefined(t, Enum.Parse(t, pascal, true)) && Enum.GetNames(t).Length > 0, name);
                Assert.AreEqual(value, Convert.ToInt64(Enum.Parse(t, pascal, true)), name + " -> " + t.Name + "." + pascal);
                int n; seen.TryGetValue(t, out n); seen[t] = n + 1;
            }
            foreach (var t in new[] { typeof(EnvLightStatus), typeof(EnvLightMethod), typeof(EnvLightPixelFormat), typeof(EnvLightOrigin), typeof(EnvLightEncoding), typeof(EnvLightCubemapFormat) })
            {
                int n; seen.TryGetValue(t, out n);
                Assert.AreEqual(Enum.GetValues(t).Length, n, "every " + t.Name + " value has a #define");
            }
        }
    }
}
