"""The search tree and its nearest-neighbour index.

The index is handed to the RRT as an object (OMPL's `NearestNeighbors`): any `NearestNeighbors`
works; the paper's is `PositionIndex`. A tree holds thousands of states but at most a few
hundred distinct positions, so that index holds positions, each with the list of nodes that
stand on it: a nearest query is one matrix-vector product over the positions, then a uniform
pick among that position's nodes.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from carrt.state import Position, State, position


class NearestNeighbors(ABC):
    """The tree's expandable nodes, for nearest queries: what the RRT asks "which node is
    nearest to the random point q". Cleared at the start of every run."""

    @abstractmethod
    def clear(self) -> None:
        """Forget every node."""

    @abstractmethod
    def add(self, position: Position, node: int) -> None:
        """Index `node`, which stands on `position`."""

    @abstractmethod
    def nearest(self, qx: float, qy: float, u: float) -> int:
        """The node nearest to the point (qx, qy); u in [0, 1) breaks ties among nodes."""

    @abstractmethod
    def __len__(self) -> int: ...


class PositionIndex(NearestNeighbors):
    """Nearest position to a query point, among the positions of expandable nodes.

    Cell (x, y) stands at its centre (x + 0.5, y + 0.5), so queries drawn uniformly from the
    map's bounding box [0, width) x [0, height) fall on each cell's own square with equal
    probability. argmin |p - q|^2 = argmin (|p|^2 - 2 p.q), one product with rows
    (px, py, |p|^2) and the vector (-2 qx, -2 qy, 1).
    """

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        self.positions: list[Position] = []
        self.nodes: list[list[int]] = []
        self._slot: dict[Position, int] = {}
        self._rows = np.empty((0, 3))
        self._pending: list[tuple[float, float, float]] = []

    def add(self, position: Position, node: int) -> None:
        slot = self._slot.get(position)
        if slot is None:
            self._slot[position] = len(self.positions)
            self.positions.append(position)
            self.nodes.append([node])
            cx, cy = position[0] + 0.5, position[1] + 0.5
            self._pending.append((cx, cy, cx * cx + cy * cy))
        else:
            self.nodes[slot].append(node)

    def nearest(self, qx: float, qy: float, u: float) -> int:
        """The node nearest to (qx, qy); u in [0, 1) picks among the nodes on that position.

        A query inside a cell's square is nearer to that cell's centre than to any other cell's
        (the squares are the centres' Voronoi regions), so where that cell is indexed it is the
        answer, found by a dict lookup; otherwise the product above. Two distinct positions tie
        only on a set of queries of measure zero (the squares' edges, left to argmin); argmin
        then takes the first one added.
        """
        cx, cy = int(qx), int(qy)
        if cx != qx and cy != qy and qx > 0.0 and qy > 0.0:
            slot = self._slot.get((cx, cy))
            if slot is not None:
                nodes = self.nodes[slot]
                return nodes[int(u * len(nodes))]
        if self._pending:
            self._rows = np.vstack([self._rows, np.array(self._pending)])
            self._pending.clear()
        k = int(np.argmin(self._rows @ np.array((-2.0 * qx, -2.0 * qy, 1.0))))
        nodes = self.nodes[k]
        return nodes[int(u * len(nodes))]

    def __len__(self) -> int:
        return len(self.positions)


class Tree:
    """States as nodes, each with its parent.

    With `dedupe` (carrt's default) a state joins once: an expansion that reaches a state the
    tree holds adds nothing. Without it, every expansion adds a node, as a tree of motions
    does when it never compares states (the paper does not say which it does): a state reached
    twice then stands twice in the index, and is twice as likely to be expanded again.
    """

    def __init__(self, index: NearestNeighbors | None = None, dedupe: bool = True) -> None:
        self.states: list[State] = []
        self.parents: list[int] = []
        # the action that made each node from its parent (-1 for a root): a node's path
        self.actions: list[int] = []
        # the first node of every state
        self.node_of: dict[State, int] = {}
        self.index = index if index is not None else PositionIndex()
        self.dedupe = bool(dedupe)

    def add(
        self, state: State, parent: int, expandable: bool = True, action: int = -1
    ) -> int | None:
        """Add `state` as a child of `parent` (-1 for a root), made from it by `action`; None if
        it is in the tree already and the tree dedupes. Without dedupe a state seen before still
        gets a node of its own, but `node_of` keeps its first.

        A state that ends the game (goal, lava) joins the tree but not the index: it is never
        chosen for expansion.
        """
        if state in self.node_of:
            if self.dedupe:
                return None
            node = len(self.states)
            self.states.append(state)
            self.parents.append(parent)
            self.actions.append(action)
            if expandable:
                self.index.add(position(state), node)
            return node
        node = len(self.states)
        self.node_of[state] = node
        self.states.append(state)
        self.parents.append(parent)
        self.actions.append(action)
        if expandable:
            self.index.add(position(state), node)
        return node

    def path(self, node: int) -> list[int]:
        """The actions from the root to `node`, each taken from its parent."""
        actions = []
        while self.parents[node] >= 0:
            actions.append(self.actions[node])
            node = self.parents[node]
        return actions[::-1]

    def __len__(self) -> int:
        return len(self.states)
