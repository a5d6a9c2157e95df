"""The function-length scan (function_lengths.py) on made-up sources whose function lengths are known, and the
flag scan (flag_names_in_library.py) on literals that do and do not name a flag."""
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from function_lengths import blank_non_code, functions  # noqa: E402
from flag_names_in_library import FLAG  # noqa: E402


def body(n):
    """n statement lines."""
    return "".join(f"  x += {i};\n" for i in range(n))


def lengths(source):
    return {name: last - first + 1 for name, first, last in functions(blank_non_code(source))}


class FunctionLengths(unittest.TestCase):
    def test_a_function_counts_from_its_declaration_to_its_closing_brace(self):
        self.assertEqual(lengths("int f(int x) {\n" + body(118) + "}\n"), {"f": 120})
        self.assertEqual(lengths("int\ng(int x,\n  int y) {\n" + body(5) + "}\n"), {"g": 9})

    def test_namespaces_classes_and_member_definitions(self):
        src = ("namespace a {\nnamespace {\nstruct S {\n  int m() const {\n" + body(3) + "  }\n};\n}  // namespace\n"
               "S::S(int v) : v_{v}, w_(2) {\n" + body(4) + "}\n"
               "template <class T>\nvoid t(T) {\n" + body(2) + "}\n}  // namespace a\n")
        self.assertEqual(lengths(src), {"m": 5, "S::S": 6, "t": 5})

    def test_lambdas_count_toward_their_function_and_alone_at_namespace_scope(self):
        src = "void f() {\n  auto g = [](int y) {\n" + body(10) + "  };\n}\nconst auto h = [](int z) {\n" + body(3) + "};\n"
        self.assertEqual(lengths(src), {"f": 14, "h": 5})

    def test_braces_in_comments_literals_and_directives_do_not_count(self):
        src = ('// } {\n#define X {\nconst char* s = "}{";\nchar c = \'{\';\nconst char* r = R"(}})";\n'
               "/* { */ int f() {\n  return 1;  // }\n}\n")
        self.assertEqual(lengths(src), {"f": 3})

    def test_initialisers_enums_and_classes_are_not_functions(self):
        src = "enum class E {\n  a,\n  b,\n};\nconst int k[] = {\n" + "  1,\n" * 200 + "};\nstruct P {\n  int a;\n};\n"
        self.assertEqual(lengths(src), {})


class FlagNames(unittest.TestCase):
    def test_a_literal_names_a_flag_when_it_has_two_dashes_and_a_letter(self):
        literals = []
        blank_non_code('f("use --weld exact"); g("--corners"); // "--in-comment"\nh("a -- b", "x--y", "---");\n',
                       literals)
        self.assertEqual([text for _, text in literals if FLAG.search(text)], ["use --weld exact", "--corners"])


if __name__ == "__main__":
    unittest.main()
