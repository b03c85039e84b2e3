"""The search tree: the one mutable object a run owns. Node ids are paper-style paths."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Node", "Tree", "ROOT_ID"]

ROOT_ID = "1"


@dataclass(slots=True)
class Node:
    """One state of the search: reached from its parent by a chunk of atomic actions."""

    id: str
    parent: str | None
    depth: int
    actions: tuple[str, ...] = ()  # the chunk executed from the parent
    prefix: tuple[str, ...] = ()  # every atomic action from the root's reset
    key: str = ""  # φ's key of the first action
    created: int = 0  # iteration
    value: float = 0.0  # V, the judge's value when created
    q: float = 0.0
    n: int = 0
    vmax: float = float("-inf")  # the largest judge value in the subtree
    screenshot: str = ""
    a11y: str = ""
    facts: str = ""  # the narrator's account of the chunk's effect
    intent: str = ""  # the planned step that proposed the chunk, in the planner's words
    code: str = ""  # a call_code_agent node's result as narration reads it (alpha_trace/code)
    children: list[str] = field(default_factory=list)
    expanded: bool = False
    terminal: bool = False  # the chunk ended in done() or fail()
    exhausted: bool = False  # no selectable node left below
    abandoned: bool = False  # its expansion was abandoned (a skipped call)

    @property
    def last_action(self) -> str:
        return self.actions[-1] if self.actions else ""

    @property
    def selectable(self) -> bool:
        return not (self.terminal or self.exhausted or self.abandoned)


class Tree:
    """A flat tree indexed by node id."""

    def __init__(self) -> None:
        self.nodes: dict[str, Node] = {ROOT_ID: Node(id=ROOT_ID, parent=None, depth=0, q=-1.0, n=0)}

    @property
    def root(self) -> Node:
        return self.nodes[ROOT_ID]

    def __getitem__(self, node_id: str) -> Node:
        return self.nodes[node_id]

    def __len__(self) -> int:
        return len(self.nodes)

    def add_child(self, parent_id: str, actions: tuple[str, ...], key: str, iteration: int) -> Node:
        parent = self.nodes[parent_id]
        child_id = f"{parent_id}.{len(parent.children) + 1}"
        node = Node(id=child_id, parent=parent_id, depth=parent.depth + 1, actions=actions,
                    prefix=parent.prefix + actions, key=key, created=iteration)
        self.nodes[child_id] = node
        parent.children.append(child_id)
        return node

    def children(self, node_id: str) -> list[Node]:
        return [self.nodes[c] for c in self.nodes[node_id].children]

    def path(self, node_id: str) -> list[Node]:
        """Root first, ending at node_id."""
        out = []
        cur: str | None = node_id
        while cur is not None:
            node = self.nodes[cur]
            out.append(node)
            cur = node.parent
        return out[::-1]

    def path_ids(self, node_id: str) -> tuple[str, ...]:
        return tuple(n.id for n in self.path(node_id))
