"""DifferentialDrivePlant, PIController, PlanarBodyPose and WheelSpeedDrive
convert to AutoDiffXd and Expression; the closed tracking loop linearizes
to the analytic Jacobian, the MultibodyPlant one to finite differences."""

import dataclasses
import math

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.symbolic import Expression, Variable
from pydrake.systems.framework import DiagramBuilder
from pydrake.autodiffutils import (
    ExtractGradient, ExtractValue, InitializeAutoDiff)
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import ConstantVectorSource, Linearize

import drake_adaptive as da
from drake_adaptive import (
    ControllerParams, DifferentialDrivePlant, DifferentialDrivePlant_, Mode,
    PIController, PIController_, RobotParams, linearize_tracking_loop)
from conftest import SCENARIOS
from drake_adaptive.loop.diagram import robot_system
from drake_adaptive.loop.linearize import (
    converted_with_pd_gains, discrete_state_vector, linearize_period,
    set_discrete_state_vector)


def _tracking(builder, pi, pose, wheels):
    """Closes the controller ``pi`` in motion tracking between a ``pose``
    output and a ``wheels`` input in ``builder``, the reference an input
    and the pose an output of the built diagram."""
    mode = builder.AddNamedSystem("mode", ConstantVectorSource(
        [float(Mode.MOTION_TRACKING)]))
    builder.Connect(pose, pi.get_pose_input_port())
    builder.Connect(mode.get_output_port(), pi.get_mode_input_port())
    builder.Connect(pi.get_wheel_velocities_output_port(), wheels)
    builder.ExportInput(pi.get_reference_input_port(), "reference")
    builder.ExportOutput(pose, "pose")
    return builder.Build()


def tracking_loop(*, pose, integrals=(0.0, 0.0), controller=None):
    """Plant + controller in motion tracking, the reference an input."""
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", DifferentialDrivePlant(
        period=0.1, initial_pose=pose))
    pi = builder.AddNamedSystem("controller", PIController(
        controller=controller))
    diagram = _tracking(builder, pi, plant.get_pose_output_port(),
                        plant.get_wheel_velocities_input_port())
    context = diagram.CreateDefaultContext()
    pi.GetMyMutableContextFromRoot(context).SetDiscreteState(
        0, np.asarray(integrals, float))
    return diagram, context, plant, pi


def diagram_jacobian(diagram, context, reference):
    """(A, B, x+) of the wired diagram's update by AutoDiffXd, the state in
    the order of ``linearize_tracking_loop`` (plant, then controller): an
    independent check of the helper's composition."""
    groups = range(context.num_discrete_state_groups())
    sizes = [context.get_discrete_state(k).size() for k in groups]
    x0 = np.concatenate([context.get_discrete_state(k).CopyToVector()
                         for k in groups])
    seeded = InitializeAutoDiff(np.concatenate([x0, reference])).ravel()
    loop = diagram.ToAutoDiffXd()
    ad_context = loop.CreateDefaultContext()
    offsets = np.cumsum([0] + sizes)
    for k in groups:
        ad_context.SetDiscreteState(k, seeded[offsets[k]:offsets[k + 1]])
    loop.GetInputPort("reference").FixValue(ad_context, seeded[len(x0):])
    updated = loop.EvalUniquePeriodicDiscreteUpdate(ad_context)
    x_next = np.concatenate([updated.get_vector(k).CopyToVector()
                             for k in range(updated.num_groups())])
    jacobian = ExtractGradient(x_next)
    return (jacobian[:, :len(x0)], jacobian[:, len(x0):],
            ExtractValue(x_next).ravel())


def analytic_jacobian(*, D, s0, T, b, g: ControllerParams):
    """A (7x7) and B (7x2) of the sampled loop at pose (0, 0, 0), reference
    (D, 0), forward speed s0 > 0 unsaturated, ω = 0. State: u, v, θ,
    applied v_r, v_l (plant), ∫e_x, ∫α (controller). Derivation:
    e_x = du cosθ + dv sinθ, α = atan2(dv cosθ - du sinθ, e_x);
    at the point ∂e_x = (-1, 0, 0 | u_d: 1, v_d: 0),
    ∂α = (0, -1/D, -1 | u_d: 0, v_d: 1/D). s = kp e_x + ki I1,
    ω = kh α + kih I2; v_r,l = s ± bω. The plant moves along the chord:
    u+ = u + sT cos(θ + ωT/2), v+ = v + sT sin(θ + ωT/2), θ+ = θ + ωT."""
    de_x = np.array([-1.0, 0, 0, 0, 0, 0, 0]), np.array([1.0, 0])
    da = np.array([0, -1.0 / D, -1.0, 0, 0, 0, 0]), np.array([0, 1.0 / D])
    e1, e2 = np.eye(7)[5], np.eye(7)[6]
    ds = (g.distance_gain() * de_x[0] + g.ki_distance * e1,
          g.distance_gain() * de_x[1])
    dw = (g.kp_heading * da[0] + g.ki_heading * e2, g.kp_heading * da[1])
    A, B = np.zeros((7, 7)), np.zeros((7, 2))
    rows = {
        0: (np.eye(7)[0] + T * ds[0], T * ds[1]),
        1: (np.eye(7)[1] + s0 * T * np.eye(7)[2] + s0 * T * T / 2 * dw[0],
            s0 * T * T / 2 * dw[1]),
        2: (np.eye(7)[2] + T * dw[0], T * dw[1]),
        3: (ds[0] + b * dw[0], ds[1] + b * dw[1]),
        4: (ds[0] - b * dw[0], ds[1] - b * dw[1]),
        5: (e1 + T * de_x[0], T * de_x[1]),
        6: (e2 + T * da[0], T * da[1]),
    }
    for k, (a_row, b_row) in rows.items():
        A[k], B[k] = a_row, b_row
    return A, B


@pytest.mark.parametrize("ki_distance", [0.0, 2.0])
def test_closed_loop_linearization_matches_analytic_jacobian(ki_distance):
    g = ControllerParams(ki_distance=ki_distance)
    D = 0.004  # d_n: the planner's step ahead
    A_ad, B_ad, x_next = linearize_tracking_loop(
        pose=(0.0, 0.0, 0.0), reference=(D, 0.0), integrals=(0.001, 0.0),
        controller=g)
    s0 = g.distance_gain() * D + g.ki_distance * 0.001
    assert s0 < RobotParams().v_max  # the unsaturated branch
    A, B = analytic_jacobian(D=D, s0=s0, T=0.1, b=RobotParams().half_axle,
                             g=g)
    np.testing.assert_allclose(A_ad, A, atol=1e-12)
    np.testing.assert_allclose(B_ad, B, atol=1e-12)
    # Straight-line motion: the next state is on the line.
    np.testing.assert_allclose(
        x_next, [s0 * 0.1, 0, 0, s0, s0, 0.001 + D * 0.1, 0], atol=1e-15)
    # The wired diagram (plant, then controller) linearizes to the same
    # map, and its float simulation agrees with the AutoDiffXd value.
    diagram, context, plant, pi = tracking_loop(
        pose=(0.0, 0.0, 0.0), integrals=(0.001, 0.0), controller=g)
    A_d, B_d, x_d = diagram_jacobian(diagram, context, [D, 0.0])
    np.testing.assert_allclose(A_d, A_ad, atol=1e-15)
    np.testing.assert_allclose(B_d, B_ad, atol=1e-15)
    diagram.GetInputPort("reference").FixValue(context, [D, 0.0])
    updated = diagram.EvalUniquePeriodicDiscreteUpdate(context)
    np.testing.assert_allclose(np.concatenate(
        [updated.get_vector(k).value() for k in range(2)]), x_next,
        atol=1e-15)
    # The loop is stable about the line: the along-track and heading
    # dynamics have their poles inside the unit circle, except the pure
    # integrators of position along the line.
    assert np.abs(np.linalg.eigvals(A)).max() <= 1.0 + 1e-12


def test_closed_loop_helper_off_the_line_matches_finite_differences():
    """Away from the straight line (turning, heading off): the helper's
    Jacobians against central differences of the float loop."""
    pose, reference = (0.3, -0.2, 0.7), (0.303, -0.1965)
    integrals, applied = (0.002, 0.01), (0.05, 0.03)
    lin = linearize_tracking_loop(pose=pose, reference=reference,
                                  integrals=integrals, applied=applied)

    def step(z):
        return np.asarray(linearize_tracking_loop(
            pose=z[:3], reference=z[7:], integrals=z[5:7],
            applied=z[3:5]).x_next)

    z0 = np.array([*pose, *applied, *integrals, *reference])
    h = 1e-7
    numeric = np.column_stack([
        (step(z0 + h * e) - step(z0 - h * e)) / (2 * h)
        for e in np.eye(len(z0))])
    np.testing.assert_allclose(np.hstack([lin.A, lin.B]), numeric,
                               atol=1e-6)
    assert 0.0 < np.hypot(*(lin.x_next[:2] - pose[:2]))


def test_linearize_works_on_the_plant_and_on_the_controller_alone():
    """pydrake's Linearize (which needs one discrete state group) on each
    system: the plant at rest (an equilibrium) and in straight-line motion,
    the controller while tracking (not an equilibrium: its integral grows,
    hence ``equilibrium_check_tolerance=inf``)."""
    T, b, theta = 0.1, RobotParams().half_axle, 0.3
    plant = DifferentialDrivePlant(initial_pose=(1.0, 2.0, theta))
    context = plant.CreateDefaultContext()
    plant.get_wheel_velocities_input_port().FixValue(context, [0.0, 0.0])
    rest = Linearize(plant, context)
    np.testing.assert_allclose(rest.A(), np.diag([1, 1, 1, 0, 0]),
                               atol=1e-12)
    c, s_ = math.cos(theta), math.sin(theta)
    np.testing.assert_allclose(rest.B(), [
        [T / 2 * c, T / 2 * c], [T / 2 * s_, T / 2 * s_],
        [T / (2 * b), -T / (2 * b)], [1, 0], [0, 1]], atol=1e-12)

    plant = DifferentialDrivePlant(initial_pose=(0.0, 0.0, 0.0))
    context = plant.CreateDefaultContext()
    plant.get_wheel_velocities_input_port().FixValue(context, [0.2, 0.2])
    model = Linearize(plant, context, equilibrium_check_tolerance=np.inf)
    s = 0.2
    assert model.time_period() == T
    A = np.eye(5)
    A[1, 2] = s * T  # v+ = v + sT sin θ
    A[3:, :] = 0.0   # the applied speeds are the inputs, not the state
    np.testing.assert_allclose(model.A(), A, atol=1e-12)
    B = np.array([[T / 2, T / 2], [s * T * T / (4 * b), -s * T * T / (4 * b)],
                  [T / (2 * b), -T / (2 * b)], [1, 0], [0, 1]])
    np.testing.assert_allclose(model.B(), B, atol=1e-12)
    np.testing.assert_allclose(model.C(), np.eye(5)[:3])  # the pose port

    pi = PIController()
    pi_context = pi.CreateDefaultContext()
    pi.get_pose_input_port().FixValue(pi_context, [0.0, 0.0, 0.0])
    pi.get_reference_input_port().FixValue(pi_context, [0.004, 0.0])
    pi.get_mode_input_port().FixValue(pi_context,
                                      [float(Mode.MOTION_TRACKING)])
    pi_model = Linearize(
        pi, pi_context,
        input_port_index=pi.get_reference_input_port().get_index(),
        output_port_index=pi.get_wheel_velocities_output_port().get_index(),
        equilibrium_check_tolerance=np.inf)
    g = ControllerParams()
    # Integrals: ∫e_x += e_x T, ∫α += α T; e_x = u_d, α = v_d / D.
    np.testing.assert_allclose(pi_model.A(), np.eye(2))
    np.testing.assert_allclose(pi_model.B(), [[T, 0], [0, T / 0.004]],
                               atol=1e-12)
    # Wheels: v ± bω with v = kp e_x, ω = kh α + kih ∫α.
    np.testing.assert_allclose(
        pi_model.D(), [[g.distance_gain(), b * g.kp_heading / 0.004],
                       [g.distance_gain(), -b * g.kp_heading / 0.004]],
        atol=1e-9)


def test_closed_loop_helper_rejects_a_bad_point():
    with pytest.raises(ValueError, match="pose: expected 3 finite"):
        linearize_tracking_loop(pose=(0.0, math.nan, 0.0),
                                reference=(0.1, 0.0))


def test_both_systems_convert_to_every_scalar_type():
    plant = DifferentialDrivePlant(initial_pose=(1.0, 2.0, 0.3))
    pi = PIController()
    assert isinstance(plant, DifferentialDrivePlant_[float])
    assert isinstance(plant.ToAutoDiffXd(), DifferentialDrivePlant_[
        AutoDiffXd])
    assert isinstance(plant.ToSymbolic(), DifferentialDrivePlant_[
        Expression])
    assert isinstance(pi.ToAutoDiffXd(), PIController_[AutoDiffXd])
    assert isinstance(pi.ToSymbolic(), PIController_[Expression])
    # Parameters survive conversion.
    converted = plant.ToAutoDiffXd()
    assert converted.robot == plant.robot and converted.period == 0.1
    x0 = converted.CreateDefaultContext().get_discrete_state(0).CopyToVector()
    assert [x.value() for x in x0] == [1.0, 2.0, 0.3, 0.0, 0.0]


@pytest.mark.parametrize("mode", list(Mode))
@pytest.mark.parametrize("reference", [(0.3, 0.1), (0.02, -0.01),
                                       (-0.5, 0.0), (0.0, 0.0)])
def test_symbolic_and_float_paths_agree(mode, reference):
    """The generic path (Expression, with variables for the inputs) evaluated
    at a point equals the float path there, in every mode, saturated or
    not (the first reference saturates the wheels)."""
    pi = PIController(controller=ControllerParams(ki_distance=1.0))
    symbolic = pi.ToSymbolic()
    names = ["u", "v", "th", "ud", "vd", "m"]
    x = [Variable(n) for n in names]
    ctx = symbolic.CreateDefaultContext()
    symbolic.get_pose_input_port().FixValue(ctx, [Expression(v) for v in
                                                  x[:3]])
    symbolic.get_reference_input_port().FixValue(
        ctx, [Expression(x[3]), Expression(x[4])])
    symbolic.get_mode_input_port().FixValue(ctx, [Expression(x[5])])
    ctx.SetDiscreteState(0, [Expression(0.05), Expression(-0.02)])
    wheels = symbolic.get_wheel_velocities_output_port().Eval(ctx)
    integrals = symbolic.EvalUniquePeriodicDiscreteUpdate(ctx).value()
    pose = (0.01, -0.02, 0.4)
    env = dict(zip(x, [*pose, *reference, float(mode)]))

    float_ctx = pi.CreateDefaultContext()
    pi.get_pose_input_port().FixValue(float_ctx, pose)
    pi.get_reference_input_port().FixValue(float_ctx, reference)
    pi.get_mode_input_port().FixValue(float_ctx, [float(mode)])
    float_ctx.SetDiscreteState(0, [0.05, -0.02])
    expected = pi.get_wheel_velocities_output_port().Eval(float_ctx)
    np.testing.assert_allclose([w.Evaluate(env) for w in wheels], expected,
                               atol=1e-12)
    np.testing.assert_allclose(
        [i.Evaluate(env) for i in integrals],
        pi.EvalUniquePeriodicDiscreteUpdate(float_ctx).value(), atol=1e-12)


def test_symbolic_plant_dynamics_print_and_match_float():
    plant = DifferentialDrivePlant(initial_pose=(1.0, 2.0, 0.3))
    symbolic = plant.ToSymbolic()
    v_r, v_l = Variable("v_r"), Variable("v_l")
    ctx = symbolic.CreateDefaultContext()
    symbolic.get_wheel_velocities_input_port().FixValue(
        ctx, [Expression(v_r), Expression(v_l)])
    u_next, v_next, theta_next = symbolic.EvalUniquePeriodicDiscreteUpdate(
        ctx).get_vector(0).CopyToVector()[:3]
    assert "v_r" in str(theta_next) and "min(max(" in str(theta_next)
    for wheels in [(0.3, 0.1), (0.2, 0.2), (0.9, -0.9)]:
        float_ctx = plant.CreateDefaultContext()
        plant.get_wheel_velocities_input_port().FixValue(float_ctx, wheels)
        expected = plant.EvalUniquePeriodicDiscreteUpdate(
            float_ctx).get_vector(0).CopyToVector()[:3]
        env = {v_r: wheels[0], v_l: wheels[1]}
        np.testing.assert_allclose(
            [e.Evaluate(env) for e in (u_next, v_next, theta_next)],
            expected, atol=1e-12)


def test_autodiff_takes_the_active_branch_of_the_clip():
    """A wheel clipped at v_max has zero derivative; a free one has 1."""
    plant = DifferentialDrivePlant().ToAutoDiffXd()
    ctx = plant.CreateDefaultContext()
    plant.get_wheel_velocities_input_port().FixValue(
        ctx, [AutoDiffXd(0.9, [1.0, 0.0]), AutoDiffXd(0.1, [0.0, 1.0])])
    applied = plant.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(
        0).CopyToVector()[3:]
    assert applied[0].value() == pytest.approx(0.4)
    gradient = ExtractGradient(applied)
    np.testing.assert_array_equal(gradient, [[0.0, 0.0], [0.0, 1.0]])
    assert math.isclose(applied[1].value(), 0.1)


# A robot whose every collision shape Drake differentiates on the floor
# (spheres on a half space): two sphere wheels and two sphere casters.
SPHERE_ROBOT = """<?xml version="1.0"?>
<sdf version="1.9">
  <model name="round_robot">
    <link name="chassis">
      <pose>0 0 0.06 0 0 0</pose>
      <inertial><mass>4.0</mass>
        <inertia><ixx>0.03</ixx><iyy>0.04</iyy><izz>0.05</izz>
          <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>
      <collision name="front"><pose>0.15 0 -0.03 0 0 0</pose>
        <geometry><sphere><radius>0.03</radius></sphere></geometry>
        <surface><friction><ode><mu>0.01</mu><mu2>0.01</mu2></ode>
        </friction></surface></collision>
      <collision name="back"><pose>-0.15 0 -0.03 0 0 0</pose>
        <geometry><sphere><radius>0.03</radius></sphere></geometry>
        <surface><friction><ode><mu>0.01</mu><mu2>0.01</mu2></ode>
        </friction></surface></collision>
    </link>
    <link name="right_wheel"><pose>0 -0.12 0.06 0 0 0</pose>
      <inertial><mass>0.3</mass><inertia><ixx>4e-4</ixx><iyy>4e-4</iyy>
        <izz>4e-4</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <collision name="tyre">
        <geometry><sphere><radius>0.06</radius></sphere></geometry>
      </collision></link>
    <link name="left_wheel"><pose>0 0.12 0.06 0 0 0</pose>
      <inertial><mass>0.3</mass><inertia><ixx>4e-4</ixx><iyy>4e-4</iyy>
        <izz>4e-4</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <collision name="tyre">
        <geometry><sphere><radius>0.06</radius></sphere></geometry>
      </collision></link>
    <joint name="right_wheel_joint" type="revolute"><parent>chassis</parent>
      <child>right_wheel</child>
      <axis><xyz>0 1 0</xyz><limit><effort>5</effort></limit></axis>
    </joint>
    <joint name="left_wheel_joint" type="revolute"><parent>chassis</parent>
      <child>left_wheel</child>
      <axis><xyz>0 1 0</xyz><limit><effort>5</effort></limit></axis>
    </joint>
  </model>
</sdf>
"""


def sphere_robot_plant(builder):
    """A finalized MultibodyPlant (and its SceneGraph) in ``builder``
    holding the floor and :data:`SPHERE_ROBOT`, whose model instance is
    the third returned."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import (
        AddMultibodyPlantSceneGraph, DiscreteContactApproximation)
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder,
                                                     time_step=0.001)
    # The lagged approximation keeps the last step's contact forces as
    # abstract state, which a float context cannot hand to an AutoDiffXd
    # one; SAP's own approximation keeps none.
    plant.set_discrete_contact_approximation(
        DiscreteContactApproximation.kSap)
    da.add_floor(plant)
    (instance,) = Parser(plant).AddModelsFromString(SPHERE_ROBOT, "sdf")
    plant.Finalize()
    return plant, scene_graph, instance


def multibody_tracking_loop():
    """A MultibodyPlant robot's tracking loop (plant, PlanarBodyPose,
    WheelSpeedDrive, PIController in motion tracking), the reference an
    input: the physics counterpart of :func:`tracking_loop`."""
    from drake_adaptive.loop import multibody_robot
    builder = DiagramBuilder()
    plant, scene_graph, instance = sphere_robot_plant(builder)
    base = multibody_robot.read_wheel_base(plant, scene_graph=scene_graph)
    robot = multibody_robot.robot_params_for(base)
    # The model declares no wheel gains: the drive sets them (drive=);
    # plant and drive in this one builder (export=False).
    pose, drive = multibody_robot.add_multibody_drive(
        builder, plant=plant, base=base, model_instance=instance,
        start=[0.0, 0.0, 0.0], robot=robot, period=0.1,
        drive=da.WheelDriveParams(), export=False)
    pi = builder.AddNamedSystem("controller", PIController(robot=robot))
    return _tracking(builder, pi, pose.get_pose_output_port(),
                     drive.get_wheel_velocities_input_port()), pose


def test_the_multibody_loop_converts_and_its_systems_agree_with_float():
    """The physics loop converts to AutoDiffXd and Expression; at a state
    under way the converted pose, controller and drive give the float
    values, and the drive's clip passes the derivative of a free wheel
    (1/r) and none of a clipped one."""
    diagram, pose = multibody_tracking_loop()
    symbolic = diagram.ToSymbolic()
    assert isinstance(symbolic.GetSubsystemByName(pose.get_name()),
                      da.PlanarBodyPose_[Expression])
    converted = diagram.ToAutoDiffXd()
    assert isinstance(converted.GetSubsystemByName(pose.get_name()),
                      da.PlanarBodyPose_[AutoDiffXd])
    context = diagram.CreateDefaultContext()
    diagram.GetInputPort("reference").FixValue(context, [0.3, 0.1])
    Simulator(diagram, context).AdvanceTo(0.55)  # a turn under way
    ad_context = converted.CreateDefaultContext()
    ad_context.SetTimeStateAndParametersFrom(context)
    converted.GetInputPort("reference").FixValue(
        ad_context, [AutoDiffXd(0.3), AutoDiffXd(0.1)])
    for name in ("drive", pose.get_name(), "controller"):
        system = diagram.GetSubsystemByName(name)
        twin = converted.GetSubsystemByName(name)
        for k in range(system.num_output_ports()):
            expected = system.get_output_port(k).Eval(
                system.GetMyContextFromRoot(context))
            got = ExtractValue(twin.get_output_port(k).Eval(
                twin.GetMyContextFromRoot(ad_context))).ravel()
            np.testing.assert_allclose(got, expected, rtol=1e-12,
                                       atol=1e-12)
    assert diagram.GetOutputPort("pose").Eval(context)[2] != 0.0
    drive = converted.GetSubsystemByName("drive")
    drive_context = drive.CreateDefaultContext()
    drive.get_wheel_velocities_input_port().FixValue(drive_context, [
        AutoDiffXd(0.9, [1.0, 0.0]), AutoDiffXd(0.1, [0.0, 1.0])])
    drive.get_state_input_port().FixValue(drive_context, [AutoDiffXd(
        0.0)] * drive.get_state_input_port().size())
    desired = drive.EvalUniquePeriodicDiscreteUpdate(
        drive_context).get_vector(0).CopyToVector()
    count = len(desired) // 2
    rates = desired[count:]
    r = 0.06
    np.testing.assert_allclose(ExtractValue(rates).ravel(),
                               [0.4 / r, 0.1 / r])
    np.testing.assert_allclose(ExtractGradient(rates),
                               [[0.0, 0.0], [0.0, 1.0 / r]])


def test_the_multibody_loop_linearizes_like_finite_differences():
    """One planner period of the physics loop (100 plant steps, the
    drive's sample, the pose's and the controller's updates) by
    AutoDiffXd against central differences of the float Simulator, in a
    turn under way."""
    diagram, pose = multibody_tracking_loop()
    context = diagram.CreateDefaultContext()
    reference = diagram.GetInputPort("reference")
    reference.FixValue(context, [0.3, 0.1])
    Simulator(diagram, context).AdvanceTo(0.5)
    here = diagram.GetOutputPort("pose").Eval(context)
    r = np.array([here[0] + 0.02, here[1] + 0.01])
    lin = linearize_period(diagram, context, period=0.1,
                           input_port=reference, value=r)
    x0 = discrete_state_vector(context)

    def step(x, u):
        trial = context.Clone()
        set_discrete_state_vector(trial, x)
        reference.FixValue(trial, u)
        Simulator(diagram, trial).AdvanceTo(context.get_time() + 0.1)
        return discrete_state_vector(trial)

    np.testing.assert_allclose(step(x0, r), lin.x_next, rtol=1e-9,
                               atol=1e-9)
    # The contact is stiff: over a period a step of 1e-7 m in height
    # already changes the floor's force by far more than its linear part
    # (the differences at 1e-4 ... 1e-7 disagree with each other); from
    # 3e-8 down to 1e-9 they agree, with each other and with AutoDiffXd.
    h = 1e-8
    numeric = np.column_stack(
        [(step(x0 + h * e, r) - step(x0 - h * e, r)) / (2 * h)
         for e in np.eye(len(x0))]
        + [(step(x0, r + h * e) - step(x0, r - h * e)) / (2 * h)
           for e in np.eye(2)])
    scale = np.abs(numeric).max()
    np.testing.assert_allclose(np.hstack([lin.A, lin.B]), numeric,
                               atol=1e-5 * scale)
    # Not a trivial map: the reference moves the wheels' set point.
    assert np.abs(lin.B).max() > 1.0


def test_the_converted_plant_keeps_the_wheel_gains():
    diagram, _ = multibody_tracking_loop()
    plant = diagram.GetSubsystemByName("plant")
    twin = converted_with_pd_gains(diagram).GetSubsystemByName("plant")
    for index in plant.GetJointActuatorIndices():
        assert twin.get_joint_actuator(index).has_controller()
        assert twin.get_joint_actuator(index).get_controller_gains().d == (
            plant.get_joint_actuator(index).get_controller_gains().d)


FIG7 = SCENARIOS / "fig7_four_squares.yaml"


def robot_system_named(diagram, name: str) -> bool:
    return diagram.GetSubsystemByName("robot").HasSubsystemNamed(name)


def _pose_values(diagram, context):
    # The robot's systems are inside its sub-Diagram ("robot").
    box = diagram.GetSubsystemByName("robot")
    plant = box.GetSubsystemByName("plant")
    if box.HasSubsystemNamed("planar_pose"):
        plant = box.GetSubsystemByName("planar_pose")
    return ExtractValue(plant.GetOutputPort("pose").Eval(
        plant.GetMyContextFromRoot(context))).ravel()


@pytest.mark.parametrize("noisy", [False, True])
@pytest.mark.parametrize("robot", ["kinematic", "multibody"])
def test_a_whole_robot_diagram_converts(robot, noisy):
    """Every system of a robot's diagram converts, the planner and the
    sonar to their twins (systems/_twins.py), the plant, pose, drive and
    controller to their own instantiations."""
    scenario = da.load_scenario(FIG7)
    if noisy:
        scenario.noise.miss_probability = 0.1
        scenario.noise.drift_heading = 0.01
    diagram = da.build_diagram(scenario, 1, robot=robot)
    box = diagram.GetSubsystemByName("robot")
    assert box.HasSubsystemNamed("range_noise") is noisy
    # The noise models convert to AutoDiffXd only (systems/_twins.py).
    for convert in ("ToAutoDiffXd",) + (() if noisy else ("ToSymbolic",)):
        other = getattr(diagram, convert)()
        assert ({s.get_name() for s in other.GetSystems()}
                == {s.get_name() for s in diagram.GetSystems()})
        # The robot's own systems, inside its box, too.
        assert ({s.get_name() for s in other.GetSubsystemByName(
            "robot").GetSystems()}
                == {s.get_name() for s in box.GetSystems()})


@pytest.mark.parametrize("noisy", [False, True])
def test_the_converted_diagram_runs_the_float_run(noisy):
    """The converted kinematic diagram simulated 20 s (obstacle avoidance
    under way; with noisy ranges and odometry too) follows the float run
    to rounding; the twins' outputs carry no derivative (the cut), the
    plant's do."""
    scenario = da.load_scenario(FIG7)
    if noisy:
        scenario.noise.miss_probability = 0.1
        scenario.noise.range_sigma = 0.01
        scenario.noise.drift_heading = 0.01
        scenario.noise.drift_distance = 0.01
    diagram = da.build_diagram(scenario, 1)
    assert robot_system_named(diagram, "odometry") is noisy
    context = diagram.CreateDefaultContext()
    Simulator(diagram, context).AdvanceTo(20.0)
    converted = diagram.ToAutoDiffXd()
    ad_context = converted.CreateDefaultContext()
    plant = robot_system(converted, "plant")
    plant_context = plant.GetMyMutableContextFromRoot(ad_context)
    state = plant_context.get_discrete_state(0).CopyToVector()
    seeded = InitializeAutoDiff(ExtractValue(state)).ravel()
    plant_context.SetDiscreteState(0, seeded)
    from pydrake.systems.analysis import Simulator_
    Simulator_[AutoDiffXd](converted, ad_context).AdvanceTo(20.0)
    np.testing.assert_allclose(_pose_values(converted, ad_context),
                               _pose_values(diagram, context), atol=1e-8)
    modes = diagram.GetSubsystemByName("mode_log").FindLog(context).data()
    assert (modes == float(Mode.OBSTACLE_AVOIDANCE)).any()
    planner = robot_system(converted, "planner")
    reference = planner.GetOutputPort("reference").Eval(
        planner.GetMyContextFromRoot(ad_context))
    assert all(x.derivatives().size == 0 for x in reference)
    pose = plant.get_pose_output_port().Eval(plant_context)
    assert ExtractGradient(pose).shape == (3, 5)


# A run tuned in the float context (set_params, set_start), with noise on
# so that every twin (planner, ring, both noise models) takes part.
def _tuned_robot(builder, **extra):
    from drake_adaptive.systems.noise import NoiseParams
    scenario = da.paper_scenarios()[0]
    noise = NoiseParams(range_sigma=0.01, miss_probability=0.1,
                        drift_heading=0.01, drift_distance=0.01)
    return scenario, da.add_adaptive_robot(
        builder, name="r", start=scenario.starts[0], goal=scenario.goal,
        obstacles=scenario.obstacles, noise=noise, **extra)


def _converted_run(diagram, robot, context, t, convert=None):
    """``robot``'s pose and true ranges every 0.5 s up to ``t`` in
    ``diagram`` run from ``context`` (a float context) as it is, and in the
    converted diagram from the context converted from it (Drake's
    ``SetTimeStateAndParametersFrom``): two arrays, a row per sample."""
    from pydrake.systems.analysis import Simulator_
    converted = (convert or (lambda d: d.ToAutoDiffXd()))(diagram)
    ad_context = converted.CreateDefaultContext()
    ad_context.SetTimeStateAndParametersFrom(context)
    float_context = context.Clone()
    box = converted.GetSubsystemByName(robot.diagram.get_name())
    runs = [(Simulator(diagram, float_context), robot.diagram,
             float_context, []),
            (Simulator_[AutoDiffXd](converted, ad_context), box, ad_context,
             [])]
    for k in range(1, int(round(t / 0.5)) + 1):
        for simulator, system, root, rows in runs:
            simulator.AdvanceTo(0.5 * k)
            mine = system.GetMyContextFromRoot(root)
            rows.append(np.concatenate([ExtractValue(system.GetOutputPort(
                port).Eval(mine)).ravel() for port in ("pose", "ranges")]))
    return np.array(runs[0][3]), np.array(runs[1][3])


def test_a_converted_context_runs_the_tunables_of_the_float_context():
    """The twins carry the tunables: a context converted from a float
    context with other parameters (planner, robot, sonar) runs what the
    float context runs, and a default one the build's defaults (the two
    runs differ, so the parameters reached the twins)."""
    builder = DiagramBuilder()
    scenario, robot = _tuned_robot(builder)
    diagram = builder.Build()
    default = diagram.CreateDefaultContext()
    tuned = diagram.CreateDefaultContext()
    robot.set_params(
        tuned, planner=dataclasses.replace(scenario.planner, d_s=0.3),
        robot=dataclasses.replace(scenario.robot, v_max=0.35),
        sonar=dataclasses.replace(scenario.sonar, max_range=0.6))
    float_tuned, converted_tuned = _converted_run(diagram, robot, tuned,
                                                  15.0)
    np.testing.assert_allclose(converted_tuned, float_tuned, atol=1e-9)
    float_default, converted_default = _converted_run(diagram, robot,
                                                      default, 15.0)
    np.testing.assert_allclose(converted_default, float_default, atol=1e-9)
    assert np.abs(float_tuned[:, :3] - float_default[:, :3]).max() > 1e-3
    # The tuned ring's d_e (0.6 m, the scenario's 0.65 m).
    assert float_tuned[:, 3:].max() == 0.6
    assert float_default[:, 3:].max() == scenario.sonar.max_range


def test_a_multibody_robot_converts_and_runs_the_float_run():
    """A whole MultibodyPlant robot (plant, pose, drive, controller,
    planner and ring twins) converted with its wheel gains runs, from a
    float context with a start and tunables set in it, the float run.
    Sphere wheels: Drake's AutoDiffXd contact has no cylinder on a half
    space (the shipped robot's wheels)."""
    builder = DiagramBuilder()
    plant, scene_graph, _ = sphere_robot_plant(builder)
    scenario, robot = _tuned_robot(
        builder, plant=plant, scene_graph=scene_graph,
        drive=da.WheelDriveParams())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    start = [scenario.starts[1][0], scenario.starts[1][1], 1.0]
    robot.set_start(context, start)
    robot.set_params(context, planner=dataclasses.replace(
        scenario.planner, d_s=0.3), robot=dataclasses.replace(
            robot.robot_params, v_max=0.35))
    expected, got = _converted_run(diagram, robot, context, 3.0,
                                   convert=converted_with_pd_gains)
    np.testing.assert_allclose(got, expected, atol=1e-9)
    end = expected[-1]
    assert math.hypot(end[0] - start[0], end[1] - start[1]) > 0.1
