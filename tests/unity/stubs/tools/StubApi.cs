// Lists what the stand-in assemblies declare for package code to use: every exported type and its
// public/protected members, one "Type<TAB>member" line each (accessors folded into their property or
// event, constructors as .ctor, nested types as Outer+Inner). check_stub_table.py requires each line to
// appear in stubs/CHECKED.md, so no stand-in member exists without a recorded check against Unity.
// Test hooks (StubControl, Stub*-named types and members) are left out: package code may not use them.
using System;
using System.Collections.Generic;
using System.Linq;
using System.Reflection;

static class StubApi
{
    static void Main(string[] args)
    {
        var lines = new SortedSet<string>(StringComparer.Ordinal);
        foreach (var file in args)
        {
            foreach (var t in Assembly.LoadFrom(file).GetExportedTypes())
            {
                if (t.Name.StartsWith("Stub", StringComparison.Ordinal)) continue;
                string type = t.FullName.Replace('`', '\'');
                lines.Add(type + "\t(type)");
                const BindingFlags all = BindingFlags.Public | BindingFlags.NonPublic | BindingFlags.Instance | BindingFlags.Static | BindingFlags.DeclaredOnly;
                foreach (var m in t.GetMembers(all))
                {
                    if (m.Name.StartsWith("Stub", StringComparison.Ordinal) || m is Type) continue;
                    var mb = m as MethodBase; var fi = m as FieldInfo;
                    string name = null;
                    if (mb != null)
                    {
                        if (!(mb.IsPublic || mb.IsFamily || mb.IsFamilyOrAssembly)) continue;
                        if (mb.IsSpecialName && !mb.IsConstructor && !mb.Name.StartsWith("op_", StringComparison.Ordinal))
                        {
                            int u = mb.Name.IndexOf('_');
                            name = mb.Name.Substring(u + 1);          // get_x / set_x / add_e / remove_e -> x / e
                            if (name == "Item") name = "this[]";
                        }
                        else name = mb.Name;
                    }
                    else if (fi != null)
                    {
                        if (!(fi.IsPublic || fi.IsFamily) || (t.IsEnum && fi.IsSpecialName)) continue;
                        name = fi.Name;
                    }
                    if (name != null) lines.Add(type + "\t" + name);
                }
            }
        }
        foreach (var l in lines) Console.WriteLine(l);
    }
}
