"""The demo's sections follow the spec's chapters and have names a person
reads while they run."""

from __future__ import annotations

from partfeeder.demo import SECTIONS, section_title


def test_sections_in_chapter_order():
    chapters = [section_title(t) for t in SECTIONS]
    order = [next(i for i, c in enumerate(chapters) if f"(ch. {n})" in c) for n in (2, 3, 4, 5, 6)]
    assert order == sorted(order)
    assert chapters.index("squeeze and push-grasp plans for a gripper") == 1


def test_progress_names_are_words():
    for t in SECTIONS:
        title = section_title(t)
        assert ":" not in title and "demo_section" not in title and "partfeeder." not in title
