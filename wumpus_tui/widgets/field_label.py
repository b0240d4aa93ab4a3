"""`FieldLabel`: a field's label that shows `›` while its field has the focus.

Why: Textual marks the focused field by colour only; with NO_COLOR or in a plain-text view
nothing says where typing goes (issue 13). A screen calls `mark_focused` when focus moves.
"""

from __future__ import annotations

from textual.dom import DOMNode
from textual.widget import Widget
from textual.widgets import Static

MARKER, GUTTER = "› ", "  "


class FieldLabel(Static):
    """The label above (or before) the widget with id `for_id`."""

    def __init__(self, text: str, for_id: str, *, classes: str = "", id: str | None = None):
        super().__init__(GUTTER + text, classes=classes, id=id, markup=False)
        self.text = text
        self.for_id = for_id

    def mark(self, focused: bool) -> None:
        """Show or hide the marker."""
        self.update((MARKER if focused else GUTTER) + self.text)


def mark_focused(root: DOMNode, focused: Widget | None) -> None:
    """Mark the label of the field that holds the focus (the field or a widget inside it)."""
    held: set[str] = set()
    node: DOMNode | None = focused
    while node is not None:
        if node.id:
            held.add(node.id)
        node = node.parent
    for label in root.query(FieldLabel):
        label.mark(label.for_id in held)
