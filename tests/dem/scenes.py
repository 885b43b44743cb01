"""Scene pieces shared by the verification tests."""


def add_closed_box(scene, half, friction=0.3, kn=1e9):
    """Six walls enclosing the cube [-half, half]^3, normals pointing inwards."""
    for centre, normal, axis in [
        ((0, 0, -half), (0, 0, 1), (1, 0, 0)),
        ((0, 0, half), (0, 0, -1), (1, 0, 0)),
        ((-half, 0, 0), (1, 0, 0), (0, 1, 0)),
        ((half, 0, 0), (-1, 0, 0), (0, 1, 0)),
        ((0, -half, 0), (0, 1, 0), (0, 0, 1)),
        ((0, half, 0), (0, -1, 0), (0, 0, 1)),
    ]:
        scene.add_wall(centre, normal, axis, half, half, friction=friction, normal_stiffness=kn)
