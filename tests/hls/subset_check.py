#!/usr/bin/env python3
"""Rejects constructs outside SystemC's synthesizable subset in the hls/ kernels.

clang parses one translation unit that includes the given headers and instantiates their
templates; every declaration in namespace gv::hls (Clang's JSON AST, -ast-dump-filter) is walked
and each of these is an error, reported with its file and line:

  - dynamic memory: new, delete, malloc/calloc/realloc/free;
  - pointers: a variable, field, parameter or return value of pointer type;
  - library containers and strings: any std:: type in a variable, field or parameter;
  - floating point: float or double types, floating literals;
  - exceptions and jumps: throw, try, goto;
  - recursion (a function calling itself) and virtual functions;
  - static variables in functions that are not const;
  - processes other than SC_CTHREAD (SC_THREAD, SC_METHOD), sc_event, sc_time and timed waits;
  - loops without a static bound: a for loop whose condition does not compare against a constant
    (a literal, a constexpr variable or a template parameter), and while or do loops other than
    a process's `while (true)`.

  subset_check.py --clang clang++ -I ROOT HEADER...   check the headers, exit 1 on any error
  subset_check.py --clang clang++ --self-test         plant each construct and see it rejected
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ALLOC = {"malloc", "calloc", "realloc", "free", "aligned_alloc"}
BANNED_PROCESSES = {"create_thread_process": "SC_THREAD", "create_method_process": "SC_METHOD"}


def dump(clang, include, headers, instantiations):
    with tempfile.TemporaryDirectory() as tmp:
        tu = os.path.join(tmp, "subset_tu.cpp")
        with open(tu, "w") as f:
            for h in headers:
                f.write('#include "%s"\n' % os.path.abspath(h))
            f.write(instantiations)
        cmd = [clang, "-std=c++20", "-DSC_CPLUSPLUS=201703L", "-I", include, "-fsyntax-only",
               "-Xclang", "-ast-dump=json", "-Xclang", "-ast-dump-filter=hls", tu]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit("subset_check: clang failed on %s:\n%s" % (", ".join(headers), p.stderr[-4000:]))
        out = p.stdout
    decoder, i, roots = json.JSONDecoder(), 0, []
    while True:
        while i < len(out) and out[i].isspace():
            i += 1
        if i >= len(out):
            return roots
        obj, i = decoder.raw_decode(out, i)
        roots.append(obj)


def instantiations_for(headers):
    """Explicit instantiations of the kernel templates the headers declare, so their bodies are
    checked with concrete types too."""
    text = ""
    for h in headers:
        src = open(h).read()
        for kernel, arg in (("Idwt", "257"), ("Affine", "8"), ("Blend", "8")):
            if "struct %s : sc_module" % kernel in src:
                text += "template struct gv::hls::%s<%s>;\n" % (kernel, arg)
    return text


class Checker:
    def __init__(self):
        self.errors = []
        self.file, self.line = "?", 0

    def where(self, node):
        for loc in (node.get("loc", {}), node.get("range", {}).get("begin", {})):
            loc = loc.get("expansionLoc", loc)
            if "file" in loc:
                self.file = loc["file"]
            if "line" in loc:
                self.line = loc["line"]

    def error(self, what):
        self.errors.append("%s:%d: %s" % (self.file, self.line, what))

    @staticmethod
    def qual(node):
        return node.get("type", {}).get("qualType", "")

    @staticmethod
    def outside_templates(t):
        out, depth = "", 0
        for ch in t:
            depth += ch == "<"
            if depth == 0:
                out += ch
            depth -= ch == ">"
        return out

    def check_type(self, node, role):
        t = self.qual(node)
        if role == "function":
            t = t.split("(")[0]  # the return type
        if "*" in self.outside_templates(t):
            self.error("%s '%s' has pointer type %s" % (role, node.get("name", ""), t))
        if "std::" in t:
            self.error("%s '%s' has library type %s" % (role, node.get("name", ""), t))
        for ft in ("float", "double"):
            if ft in t.replace("(", " ").replace(")", " ").replace("<", " ").replace(">", " ").split():
                self.error("%s '%s' has floating-point type %s" % (role, node.get("name", ""), t))
        for banned in ("sc_event", "sc_time"):
            if banned in t:
                self.error("%s '%s' has type %s (no events or timed waits in a kernel)" % (role, node.get("name", ""), t))

    def static_bound(self, cond):
        """True if the for condition compares the index against a constant."""
        while cond.get("kind") in ("ImplicitCastExpr", "ParenExpr", "ExprWithCleanups", "ConstantExpr"):
            cond = cond["inner"][0]
        if cond.get("kind") != "BinaryOperator" or cond.get("opcode") not in ("<", "<=", ">", ">=", "!="):
            return False
        rhs = cond["inner"][1]

        def constant(e):
            k = e.get("kind")
            if k in ("IntegerLiteral", "SubstNonTypeTemplateParmExpr"):
                return True
            if k == "DeclRefExpr":
                ref = e.get("referencedDecl", {})
                return ref.get("kind") == "NonTypeTemplateParmDecl" or "const" in ref.get("type", {}).get("qualType", "")
            if k in ("ImplicitCastExpr", "ParenExpr", "ConstantExpr", "CXXFunctionalCastExpr"):
                return all(constant(c) for c in e.get("inner", []))
            if k == "BinaryOperator":
                return all(constant(c) for c in e.get("inner", []))
            if k == "MemberExpr":  # a static constexpr member
                return "const" in e.get("type", {}).get("qualType", "")
            return False

        return constant(rhs)

    def walk(self, node, func=None, in_func_body=False):
        if not isinstance(node, dict):
            return
        self.where(node)
        k = node.get("kind")
        if node.get("isImplicit"):
            return
        if k in ("FunctionDecl", "CXXMethodDecl", "CXXConstructorDecl"):
            if node.get("virtual"):
                self.error("virtual function '%s'" % node.get("name"))
            if k != "CXXConstructorDecl":
                self.check_type(node, "function")
            func = node.get("id")
            for c in node.get("inner", []):
                self.walk(c, func, True)
            return
        if k in ("VarDecl", "FieldDecl", "ParmVarDecl"):
            self.check_type(node, {"VarDecl": "variable", "FieldDecl": "field", "ParmVarDecl": "parameter"}[k])
            if k == "VarDecl" and in_func_body and node.get("storageClass") == "static" and "const" not in self.qual(node):
                self.error("static variable '%s' in a function" % node.get("name"))
        elif k in ("CXXNewExpr", "CXXDeleteExpr"):
            self.error("dynamic memory (%s)" % ("new" if k == "CXXNewExpr" else "delete"))
        elif k == "FloatingLiteral":
            self.error("floating-point literal")
        elif k == "CXXThrowExpr":
            self.error("throw")
        elif k == "CXXTryStmt":
            self.error("try")
        elif k == "GotoStmt":
            self.error("goto")
        elif k in ("CallExpr", "CXXMemberCallExpr"):
            refs = []

            def collect(e):
                if isinstance(e, dict):
                    if e.get("kind") == "DeclRefExpr":
                        refs.append(e.get("referencedDecl"))
                    elif e.get("kind") == "MemberExpr":
                        refs.append({"id": e.get("referencedMemberDecl"), "name": e.get("name", "")})
                    for c in e.get("inner", [])[:1]:
                        collect(c)

            collect(node.get("inner", [{}])[0])
            for r in refs:
                if r is None:
                    continue
                rid = r if isinstance(r, str) else r.get("id")
                name = "" if isinstance(r, str) else r.get("name", "")
                if func is not None and rid == func:
                    self.error("recursion: '%s' calls itself" % name)
                if name in ALLOC:
                    self.error("dynamic memory (%s)" % name)
                if name in BANNED_PROCESSES:
                    self.error("%s process (only SC_CTHREAD)" % BANNED_PROCESSES[name])
                if name == "wait" and len(node.get("inner", [])) > 1:
                    args = node["inner"][1:]
                    if any("sc_time" in self.qual(a) or "sc_event" in self.qual(a) or
                           self.qual(a) in ("double", "const double") for a in args) or len(args) > 1:
                        self.error("timed or event wait")
        elif k == "ForStmt":
            inner = node.get("inner", [])
            cond = inner[2] if len(inner) > 2 else {}
            if not cond or not self.static_bound(cond):
                self.error("for loop without a static bound")
        elif k in ("WhileStmt", "DoStmt"):
            inner = node.get("inner", [])
            cond = inner[0] if k == "WhileStmt" else (inner[1] if len(inner) > 1 else {})
            while cond.get("kind") in ("ImplicitCastExpr", "ParenExpr"):
                cond = cond["inner"][0]
            if not (cond.get("kind") == "CXXBoolLiteralExpr" and cond.get("value") is True):
                self.error("%s loop without a static bound (only a process's while (true))" %
                           ("while" if k == "WhileStmt" else "do"))
        for c in node.get("inner", []):
            self.walk(c, func, in_func_body)


def check(clang, include, headers):
    c = Checker()
    for root in dump(clang, include, headers, instantiations_for(headers)):
        c.walk(root)
    return sorted(set(c.errors))


PLANTED = {
    "new": "int* p = new int[4]; delete[] p;",
    "malloc": "void* p = malloc(4); free(p);",
    "pointer": "int x = 0; int* p = &x; (void)p;",
    "std::": "std::vector<int> v(4); (void)v;",
    "floating": "double y = 0.5; (void)y;",
    "throw": "throw 1;",
    "goto": "goto out; out:;",
    "recursion": "f(n);",
    "static variable": "static int calls = 0; ++calls;",
    "for loop without a static bound": "for (int i = 0; i < n; ++i) {}",
    "while loop without a static bound": "while (n > 0) --n;",
    "timed or event wait": "sc_core::wait(10, SC_NS);",
}


def self_test(clang, include):
    """Each planted construct must be reported; a clean kernel must not be."""
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for what, body in PLANTED.items():
            h = os.path.join(tmp, "planted.hpp")
            with open(h, "w") as f:
                f.write("#pragma once\n#include <systemc.h>\n#include <cstdlib>\n#include <vector>\n"
                        "namespace gv::hls {\ninline void f(int n) { %s }\n}\n" % body)
            errs = check(clang, include, [h])
            if not any(what in e for e in errs):
                print("self-test: planted %r was not reported (got %s)" % (what, errs))
                failures += 1
        h = os.path.join(tmp, "clean.hpp")
        with open(h, "w") as f:
            f.write("#pragma once\n#include <systemc.h>\nnamespace gv::hls {\n"
                    "inline constexpr int kN = 4;\n"
                    "inline int f(const sc_int<8> (&a)[kN]) { int s = 0; for (int i = 0; i < kN; ++i) s += a[i]; return s; }\n}\n")
        errs = check(clang, include, [h])
        if errs:
            print("self-test: a clean kernel was rejected: %s" % errs)
            failures += 1
        h = os.path.join(tmp, "thread.hpp")
        with open(h, "w") as f:
            f.write("#pragma once\n#include <systemc.h>\nnamespace gv::hls {\n"
                    "struct K : sc_module { sc_in<bool> clk; SC_HAS_PROCESS(K); explicit K(sc_module_name n) : sc_module(n) "
                    "{ SC_THREAD(run); } void run() {} };\n}\n")
        if not any("SC_THREAD" in e for e in check(clang, include, [h])):
            print("self-test: SC_THREAD was not reported")
            failures += 1
    print("self-test: %d planted constructs, %d missed" % (len(PLANTED) + 2, failures))
    return failures == 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clang", default="clang++")
    ap.add_argument("-I", dest="include", default=".")
    ap.add_argument("--self-test", action="store_true")
    ap.add_argument("headers", nargs="*")
    a = ap.parse_args()
    if a.self_test:
        sys.exit(0 if self_test(a.clang, a.include) else 1)
    if not a.headers:
        ap.error("no headers given")
    errs = check(a.clang, a.include, a.headers)
    for e in errs:
        print(e)
    print("subset_check: %d headers, %d constructs outside the synthesizable subset" % (len(a.headers), len(errs)))
    sys.exit(1 if errs else 0)


if __name__ == "__main__":
    main()
