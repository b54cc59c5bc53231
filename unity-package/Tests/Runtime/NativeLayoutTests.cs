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
            var path = Environment.GetEnvironmentVariable("ENVLIGHT_ABI_LAYOUT");
            if (string.IsNullOrEmpty(path)) Assert.Ignore("ENVLIGHT_ABI_LAYOUT not set (run tests/unity/run.sh to check the ABI)");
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
            Assert.AreEqual(3 + 8 + 8 + 6, checkedCount, "every struct and field was compared");
        }
    }
}
