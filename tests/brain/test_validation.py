"""Bad parameters are rejected when the architecture is built, naming the element and the parameter."""

import pytest

from brain.dnf import (
    Architecture,
    ArchitectureError,
    ExternalInput,
    Field,
    GaussInput,
    HebbianCoupling,
    Kernel,
    Node,
    Projection,
)


def build(*elements, connections=(), dt=0.01):
    arch = Architecture()
    for el in elements:
        arch.add(el)
    for c in connections:
        arch.connect(*c[:3], **(c[3] if len(c) > 3 else {}))
    return arch.build(dt=dt)


@pytest.mark.parametrize("tau", [0.0, -0.1, float("nan")])
def test_tau_must_be_positive(tau):
    with pytest.raises(ArchitectureError, match=r"element 'perceptual'.*tau"):
        build(Field("perceptual", (10,), tau=tau))


def test_dt_must_be_smaller_than_tau():
    with pytest.raises(ArchitectureError, match=r"element 'cos'.*tau=0\.05.*dt=0\.05"):
        build(Node("cos", tau=0.05), dt=0.05)


def test_shape_mismatch_in_a_connection():
    with pytest.raises(ArchitectureError, match=r"connection 'a' -> 'b'.*\(10,\).*\(12,\)"):
        build(Field("a", (10,)), Field("b", (12,)), connections=[("a", "b", 1.0)])


def test_projection_size_mismatch():
    with pytest.raises(ArchitectureError, match=r"connection 'a' -> 'b'.*dimension 0 has 10 cells.*has 8"):
        build(
            Field("a", (10, 4)), Field("b", (8,)), connections=[("a", "b", 1.0, {"projection": Projection((0, None))})]
        )


@pytest.mark.parametrize("floor, gate, message", [(1.5, "g", "gate_floor must be in"), (0.1, None, "needs a gate")])
def test_gate_floor_is_checked(floor, gate, message):
    arch = Architecture()
    arch.add(ExternalInput("g", ()))
    arch.add(ExternalInput("a", (10,)))
    arch.add(Field("b", (10,)))
    arch.connect("a", "b", 1.0, gate=gate, gate_floor=floor)
    with pytest.raises(ArchitectureError, match=rf"connection 'a' -> 'b'.*{message}"):
        arch.build(dt=0.01)


@pytest.mark.parametrize("floor, gate, message", [(-0.1, "g", "gate_floor must be in"), (0.1, None, "needs a gate")])
def test_hebbian_gate_floor_is_checked(floor, gate, message):
    arch = Architecture()
    arch.add(ExternalInput("g", ()))
    arch.add(Field("a", (10,)))
    arch.add(Field("b", (8,)))
    arch.add(HebbianCoupling("w", "a", "b", gate=gate, gate_floor=floor))
    with pytest.raises(ArchitectureError, match=rf"'w'.*{message}"):
        arch.build(dt=0.01)


def test_unknown_element_in_a_connection():
    with pytest.raises(ArchitectureError, match=r"connection 'a' -> 'ghost'.*target 'ghost'"):
        build(Field("a", (10,)), connections=[("a", "ghost", 1.0)])


def test_unknown_gate_of_a_coupling():
    with pytest.raises(ArchitectureError, match=r"element 'map'.*gate 'nobody'"):
        build(Field("a", (4,)), Field("b", (5,)), HebbianCoupling("map", "a", "b", gate="nobody"))


def test_gate_must_be_a_node():
    with pytest.raises(ArchitectureError, match=r"element 'map'.*gate 'b'.*0-D"):
        build(Field("a", (4,)), Field("b", (5,)), HebbianCoupling("map", "a", "b", gate="b"))


def test_kernel_sigma_must_be_positive():
    with pytest.raises(ArchitectureError, match=r"element 'f'.*sigma"):
        build(Field("f", (10,), kernel=Kernel.gauss(1.0, 0.0)))


def test_kernel_dimensions_must_match():
    with pytest.raises(ArchitectureError, match=r"element 'f'.*2 sigmas for a 3-D field"):
        build(Field("f", (4, 4, 4), kernel=Kernel.gauss(1.0, (1.0, 2.0))))


def test_bad_border_and_duplicate_name():
    with pytest.raises(ArchitectureError, match=r"element 'f'.*borders"):
        build(Field("f", (4,), borders="mirror"))
    arch = Architecture()
    arch.add(ExternalInput("x"))
    with pytest.raises(ArchitectureError, match="'x': name already used"):
        arch.add(Node("x"))


def test_gauss_input_centre_dimensions():
    with pytest.raises(ArchitectureError, match=r"element 's'.*center"):
        build(GaussInput("s", (4, 4), amplitude=1.0, center=(1.0,)))


def test_fields_have_one_to_four_dimensions():
    with pytest.raises(ArchitectureError, match=r"element 'f'.*1 to 4"):
        build(Field("f", (2, 2, 2, 2, 2)))


def test_pattern_must_be_an_input_of_the_source_shape():
    with pytest.raises(ArchitectureError, match=r"connection 'a' -> 'b'.*pattern 'p'"):
        build(
            Field("a", (4,)),
            Field("b", (4,)),
            ExternalInput("p", (5,)),
            connections=[("a", "b", 1.0, {"pattern": "p"})],
        )


def test_precision_is_double_or_single():
    with pytest.raises(ArchitectureError, match=r"element 'f'.*precision must be double or single, got 'half'"):
        build(Field("f", (4,), precision="half"))
    with pytest.raises(ArchitectureError, match=r"element 'x'.*precision must be double or single, got 'float32'"):
        build(ExternalInput("x", (4,), precision="float32"))
