#!/usr/bin/env python3
"""Rewrites the code blocks of docs/guide.md from examples/guide/src/main.rs
(the `// --- step N: title` ... `// --- end` sections), keeping the prose.
Run it after editing the program; the crate's test checks they agree."""
import re, pathlib
root = pathlib.Path(__file__).resolve().parents[2]
src = (root / "examples/guide/src/main.rs").read_text()
steps = re.findall(r"// --- step (\d+): [^\n]*\n(.*?)// --- end", src, re.S)
guide = (root / "docs/guide.md").read_text()
parts = guide.split("```rust\n")
assert len(parts) == len(steps) + 1, "one rust block a step"
out = [parts[0]]
for (n, body), rest in zip(steps, parts[1:]):
    after = rest.split("\n```", 1)[1]
    out.append(body.rstrip() + "\n```" + after)
(root / "docs/guide.md").write_text("```rust\n".join(out))
