"""Vehicle and track parameter files (YAML) -> validated dataclasses in SI units.

Units live in the YAML keys (``stiffness_kN_per_m``); inside the program everything is SI. The
keys, their units and ranges are the tables VEHICLE and TRACK (tcsim.config: ``tcsim keys``);
unknown, missing and wrong keys are reported all at once as tcsim.config.ConfigError (a
ValueError), each naming the file, the key and the reason. A file may ``extends:`` another.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from tcsim import config
from tcsim.builtin import builtin_file, names
from tcsim.config import ConfigError, Key
from tcsim.contact.layout import INCLINATIONS, MEASURING_CIRCLE_FROM_BACK
from tcsim.contact.profiles import BUILTIN as BUILTIN_PROFILES
from tcsim.contact.profiles import named_profile
from tcsim.units import ms

# Plausible ranges: wide enough for any two-axle or bogie vehicle and discrete track an engineer
# would model (light railcars to heavy freight, narrow to broad gauge), narrow enough to refuse a
# value in the wrong unit (t for kg, mm for m, N/m for kN/m, per cent for a coefficient).
_UNIT_HINTS = {
    "kg": "masses are in kg (30 t is 30000)",
    "kg m^2": "moments of inertia are in kg m^2 (1 t m^2 is 1000)",
    "m": "lengths are in metres (1435 mm is 1.435)",
    "kN/m": "stiffnesses are in kN/m (1 MN/m is 1000, 1e6 N/m is 1000)",
    "kN s/m": "damping is in kN s/m (1e4 N s/m is 10)",
    "GPa": "the shear modulus is in GPa (steel: 80-82; 8.2e10 Pa is 82)",
    "-": "a ratio, not per cent (36 % is 0.36)",
}


def _value(doc, unit, lo, hi):
    """A required number of a parameter file, plausible in [lo, hi] (its unit's hint)."""
    return Key(float, doc=doc, unit=unit, lo=lo, hi=hi, hint=_UNIT_HINTS.get(unit, ""),
               required=True)


def _text(doc):
    return Key(str, doc=doc, required=True)


_AXES = ("longitudinal", "lateral", "vertical")
_STIFFNESS_KN_PER_M = (10.0, 1e5)  # axle-box springs: rubber ~100 to leaf and coil springs ~2000
_DAMPING_KNS_PER_M = (0.0, 1e3)
VEHICLE = {
    "name": _text("vehicle name"),
    "body": {
        "mass_kg": _value("car body mass m_b; two-axle wagons: some 5 t empty to 45 t laden",
                          "kg", 1000.0, 1.2e5),
        "inertia_kgm2": {
            "roll": _value("car body moment of inertia about the longitudinal axis", "kg m^2",
                           100.0, 2e6),
            "pitch": _value("car body moment of inertia about the lateral axis", "kg m^2",
                            500.0, 1e7),
            "yaw": _value("car body moment of inertia about the vertical axis", "kg m^2",
                          500.0, 1e7),
        },
        "height_over_axle_m": _value("car body centre of mass over the wheelset axes h_b",
                                     "m", 0.0, 3.0),
        "graphics_size_m": Key(list, doc="car body box of the viewer's graphics: length, width, "
                               "height", unit="m", lo=0.0, hi=40.0, lo_open=True,
                               hint=_UNIT_HINTS["m"], required=True, length=3),
    },
    "wheelset": {
        "mass_kg": _value("wheelset mass m, some 0.5-3 t", "kg", 200.0,
                          5000.0),
        "inertia_kgm2": {
            "roll": _value("wheelset moment of inertia about the longitudinal axis", "kg m^2",
                           20.0, 1e4),
            "spin": _value("wheelset moment of inertia about its axle", "kg m^2", 2.0, 2000.0),
            "yaw": _value("wheelset moment of inertia about the vertical axis", "kg m^2",
                          20.0, 1e4),
        },
        "rolling_radius_m": _value("nominal rolling radius r_t: half the wheel diameter, "
                                   "freight 0.46", "m", 0.15, 0.7),
    },
    "semi_wheelbase_m": _value("half the wheelbase a; two-axle wagons: wheelbase some 4-12 m "
                               "(a vehicle without bogies only)", "m", 0.5, 8.0),
    "primary_suspension": {
        "stiffness_kN_per_m": {axis: _value(f"{axis} stiffness per axle box", "kN/m",
                                            *_STIFFNESS_KN_PER_M) for axis in _AXES},
        "damping_kNs_per_m": {axis: _value(f"{axis} damping per axle box", "kN s/m",
                                           *_DAMPING_KNS_PER_M) for axis in _AXES},
        "lateral_spacing_m": _value("lateral distance of the axle-box springs 2 b, about 2 m on "
                                    "standard gauge", "m", 0.5, 3.5),
    },
    "contact": {
        "wheel_profile": _text("S1002, or a profile file relative to this file: SIMPACK "
                               "(.prw), or two columns y z in mm, z up (any name, .prw too)"),
        "rail_profile": _text("60E1 (UIC60), or a profile file relative to this file: SIMPACK "
                              "(.prr), or two columns y z in mm, z up (any name, .prr too)"),
        "rail_inclination": Key(tuple(INCLINATIONS), doc="rail inclination", required=True),
        "gauge_m": _value("track gauge: standard 1.435, metre 1.0, Iberian 1.668", "m", 0.6,
                          1.8),
        "flange_back_m": _value("flange-back distance of the wheelset, standard gauge 1.360",
                                "m", 0.5, 1.75),
        "contact_distance_m": _value("lateral distance of the running circles s0: the "
                                     "flange-back distance + 2 x 70 mm, standard gauge 1.5", "m",
                                     0.6, 1.9),
        "friction_coefficient": _value("wheel-rail friction coefficient mu: wet or leaves "
                                       "0.05-0.2, dry 0.3-0.4, sanded up to 0.6", "-", 0.01,
                                       0.8),
        "shear_modulus_GPa": _value("shear modulus G of wheel and rail steel", "GPa", 40.0,
                                    120.0),
        "poisson_ratio": Key(float, doc="Poisson's ratio nu, steel 0.28-0.3", unit="-", lo=0.0,
                             hi=0.5, hi_open=True, required=True),
    },
    "bogies": {
        "frame_mass_kg": _value("bogie frame mass m_f (without wheelsets), some 1.5-7 t", "kg",
                                300.0, 1.5e4),
        "frame_inertia_kgm2": {
            axis: _value(f"bogie frame moment of inertia about the {name} axis", "kg m^2", 50.0,
                         5e4) for axis, name in (("roll", "longitudinal"), ("pitch", "lateral"),
                                                 ("yaw", "vertical"))},
        "frame_height_over_axle_m": _value("bogie frame centre of mass over the wheelset axes "
                                           "h_f (may be below them)", "m", -0.5, 1.0),
        "pivot_semi_distance_m": _value("half the distance between the bogie pivots a_p, "
                                        "coaches some 8-10 m", "m", 1.5, 15.0),
        "semi_wheelbase_m": _value("half the bogie's wheelbase a_b, some 0.9-1.6 m", "m", 0.4,
                                   2.5),
    },
    "secondary_suspension": {
        "stiffness_kN_per_m": {axis: _value(f"{axis} stiffness of the secondary spring per bogie "
                                            "side (air spring, coil springs)", "kN/m", 10.0,
                                            1e4) for axis in _AXES},
        "damping_kNs_per_m": {axis: _value(f"{axis} damping per bogie side: the spring's own and "
                                           "the secondary damper in that direction, at the "
                                           "spring", "kN s/m", *_DAMPING_KNS_PER_M)
                              for axis in _AXES},
        "lateral_spacing_m": _value("lateral distance 2 b_s of the secondary springs of a bogie",
                                    "m", 0.5, 3.5),
        "height_over_axle_m": _value("height h_s of the secondary springs' acting points over "
                                     "the wheelset axes", "m", -0.5, 2.5),
        "yaw_damper": {
            "damping_kNs_per_m": Key(float, default=0.0, doc="longitudinal damping of the yaw "
                                     "damper per bogie side, between car body and bogie frame "
                                     "(a pure damper; 0: none)", unit="kN s/m", lo=0.0, hi=3e3),
            "lateral_spacing_m": Key(float, default=2.5, doc="lateral distance of the two yaw "
                                     "dampers of a bogie", unit="m", lo=0.5, hi=3.5),
        },
        "anti_roll_bar_kNm_per_rad": Key(float, default=0.0, doc="torsional stiffness of the "
                                         "anti-roll bar between car body and bogie frame, acting "
                                         "through vertical links at the secondary springs (0: "
                                         "none)", unit="kN m/rad", lo=0.0, hi=1e5),
        "bump_stop": {
            "clearance_m": Key(float, default=0.03, doc="lateral clearance of the bump stop "
                               "between car body and bogie frame at the pivot", unit="m",
                               lo=0.0, hi=0.2),
            "stiffness_kN_per_m": Key(float, default=0.0, doc="lateral stiffness of the bump "
                                      "stop beyond its clearance (0: none)", unit="kN/m",
                                      lo=0.0, hi=1e5),
        },
    },
    "running_safety": {
        "track_shift_alpha": _value("alpha of Prud'homme's track shift limit alpha (10 + P0/3) "
                                    "kN; EN 14363: 0.85 for wagons, 1 for others", "-", 0.5,
                                    1.5),
    },
    "service": {
        "max_speed_kmh": Key(float, None, "maximum service speed the running gear is built "
                             "for: a study refuses to run the vehicle faster; null: none "
                             "declared", "km/h", 5.0, 500.0, nullable=True),
    },
}
# the running circles lie 70 mm outside the flange backs (EN 13715): s0 within this of that
_CONTACT_DISTANCE_TOLERANCE = 0.05  # m
# the sections of a bogie vehicle, and the key of a vehicle without bogies
_BOGIE_ONLY = ("bogies", "secondary_suspension")
_TWO_AXLE_ONLY = ("semi_wheelbase_m",)


def _spring_damper(what):
    """A track spring and damper to the ground."""
    return {"stiffness_kN_per_m": _value(f"{what} stiffness to the ground; track: some "
                                         "10-200 MN/m, that is 1e4-2e5 kN/m", "kN/m", 1e3, 1e7),
            "damping_kNs_per_m": _value(f"{what} damping to the ground", "kN s/m", 0.0, 1e4)}


def _mass_spring_damper(mass):
    """A track mass (flexible track) on a spring and a damper to the ground."""
    return {"mass_kg": _value(f"{mass}, some 50-1000 kg", "kg", 10.0, 1e4),
            **_spring_damper("its")}


TRACK = {
    "name": _text("track name"),
    "type": Key(("rigid", "flexible", "massless"), doc="rigid: rails fixed to the ground; "
                "flexible: the track masses below on springs and dampers (Table 1); massless: "
                "the same springs and dampers without the masses (the rail's vertical "
                "deflection quasi-static with the contact, the pad spring in series with "
                "Hertz; laterally a first-order spring-damper element in series with the "
                "contact; the wheelsets' spin by the quasi-static balance of the longitudinal "
                "creep forces, or integrated: spin): no stiff mode holds the explicit step", required=True),
    "vertical": _mass_spring_damper("rail mass under each wheel (m_t), moving vertically"),
    "lateral": _mass_spring_damper("track mass under each wheelset (m_ty), moving laterally"),
}
# the massless track's tables: its masses are not allowed; the vertical damper is declared (the
# paper's c_t), used by the quasi-static rail with rail_damper: reduced
MASSLESS_TRACK = dict(TRACK, vertical=_spring_damper("the rail's vertical (k_t, c_t; c_t unused: "
                                                      "quasi-static)"),
                      lateral=_spring_damper("the track's lateral (k_ty, c_ty), in series with "
                                             "the contact:"),
                      spin=Key(("quasi_static", "dynamic"), "quasi_static",
                               "(massless only) the wheelsets' spin: quasi_static, the "
                               "balance of the longitudinal creep forces about the axle (no "
                               "stiff mode); dynamic, integrated with the wheelset's inertia "
                               "as on the paper's track (its relaxation, about 0.3 ms, holds "
                               "the step; for vehicles whose creep saturates in two-point "
                               "contact, docs/results.md)"),
                      rail_damper=Key(("none", "reduced"), "none",
                                      "(massless only) the rail's vertical damper c_t: none, "
                                      "unused by the quasi-static rail; reduced, c_t at the "
                                      "rail's quasi-static rate (the wheel's vertical velocity "
                                      "at its contacts times k_H / (k_t + k_H), Hertz's share; "
                                      "no stiff mode): damps the wheelsets' bounce on the pad "
                                      "springs, which grows without it in the coach's two-point "
                                      "contact (docs/results.md)"))
TRACK_REFERENCE = dict(TRACK, spin=MASSLESS_TRACK["spin"],      # every type's keys (docs/keys.md)
                       rail_damper=MASSLESS_TRACK["rail_damper"])
_FLEXIBLE_ONLY = ("vertical", "lateral")


@dataclass(frozen=True)
class BogieParameters:
    """The two bogies of a bogie vehicle (SI): frame mass [kg], inertia (roll, pitch, yaw)
    [kg m^2], frame centre of mass over the axles h_f [m], pivot semi-distance a_p [m], the
    bogie's semi-wheelbase a_b [m]."""

    frame_mass: float
    frame_inertia: tuple
    frame_height: float
    pivot_semi_distance: float
    semi_wheelbase: float


@dataclass(frozen=True)
class SecondaryParameters:
    """Secondary suspension per bogie side (SI): stiffness [N/m] and damping [N s/m] as
    (longitudinal, lateral, vertical) at the springs (+-b_s, height h_s over the axles [m]);
    yaw dampers [N s/m] at +-b_yaw [m]; anti-roll bar [N m/rad]; lateral bump stop at the pivot:
    clearance [m], stiffness [N/m]."""

    stiffness: tuple
    damping: tuple
    half_spacing: float
    height: float
    yaw_damping: float
    yaw_half_spacing: float
    anti_roll: float
    bump_clearance: float
    bump_stiffness: float


@dataclass(frozen=True)
class VehicleParameters:
    """A vehicle in SI units: the two-axle car of Table 1 (bogie None: the primary suspension
    between car body and wheelsets) or a bogie vehicle (two bogies, four wheelsets; the primary
    suspension between bogie frames and wheelsets, the secondary between car body and frames).

    Inertias [kg m^2] are (roll, pitch, yaw) about the body axes (x along the track, y left,
    z up); for the wheelset pitch is the spin about the axle. Suspension values are per axle
    box: stiffness [N/m] and damping [N s/m] as (longitudinal, lateral, vertical).
    semi_wheelbase [m]: from the car body's centre to its outermost axles (a; a_p + a_b).
    """

    name: str
    body_mass: float                     # m_b [kg]
    body_inertia: tuple                  # [kg m^2]
    body_height: float                   # h_b [m] over the wheelset axes
    body_size: tuple                     # graphics box [m]
    wheelset_mass: float                 # m [kg]
    wheelset_inertia: tuple              # [kg m^2]
    rolling_radius: float                # r_t [m]
    semi_wheelbase: float                # a [m]
    suspension_stiffness: tuple          # [N/m]
    suspension_damping: tuple            # [N s/m]
    spring_half_spacing: float           # b [m], half the lateral distance of the axle boxes
    wheel_profile: str
    rail_profile: str
    rail_inclination: str                # "1:40" (tcsim.contact.layout.INCLINATIONS)
    gauge: float                         # [m]
    flange_back: float                   # [m]
    contact_distance: float              # s0 [m]
    friction: float                      # mu [-]
    shear_modulus: float                 # G [Pa]
    poisson_ratio: float                 # nu [-]
    track_shift_alpha: float = 1.0       # alpha of Prud'homme's limit alpha (10 + P0/3) kN
    max_speed: float | None = None       # maximum service speed [m/s]; None: not declared
    source: str = ""
    bogie: BogieParameters | None = None
    secondary: SecondaryParameters | None = None

    @property
    def wheelset_positions(self) -> tuple:
        """Longitudinal positions of the wheelsets from the car body's centre [m], leading
        first."""
        if self.bogie is None:
            return (self.semi_wheelbase, -self.semi_wheelbase)
        ap, ab = self.bogie.pivot_semi_distance, self.bogie.semi_wheelbase
        return (ap + ab, ap - ab, -ap + ab, -ap - ab)

    @property
    def wheelsets(self) -> int:
        return 2 if self.bogie is None else 4

    @property
    def total_mass(self) -> float:
        """Car body, bogie frames and wheelsets [kg]."""
        frames = 0.0 if self.bogie is None else 2 * self.bogie.frame_mass
        return self.body_mass + frames + self.wheelsets * self.wheelset_mass

    @property
    def static_wheel_load(self):
        """Q0 = total mass g / number of wheels [N] ((m_b + 2 m) g / 4 for Table 1's car)."""
        if self.bogie is None:
            return (self.body_mass + 2 * self.wheelset_mass) * GRAVITY / 4
        return self.total_mass * GRAVITY / (2 * self.wheelsets)


@dataclass(frozen=True)
class TrackParameters:
    """Discrete track (Table 1): rigid, or a rail mass on a spring and damper under each wheel
    (vertical) and a track mass under each wheelset (lateral); [kg], [N/m], [N s/m]. massless:
    the same springs and dampers without the masses (TRACK's type key), spin: quasi_static or
    dynamic, rail_damper: none or reduced (MASSLESS_TRACK's keys)."""

    name: str
    rigid: bool
    massless: bool = False
    vertical_mass: float = 0.0
    vertical_stiffness: float = 0.0
    vertical_damping: float = 0.0
    lateral_mass: float = 0.0
    lateral_stiffness: float = 0.0
    lateral_damping: float = 0.0
    spin: str = "quasi_static"
    rail_damper: str = "none"
    source: str = field(default="", compare=False)


GRAVITY = 9.81  # m/s^2


def parameter_files(path, kind: str = "vehicle") -> list:
    """A parameter file and the files it extends, the file itself first."""
    return config.chain(path, kind)


def _read(path_or_dict, kind: str):
    """(mapping, origin, source) of a parameter file, the files it extends merged under it,
    profile files taken relative to the file that names them; raises ConfigError."""
    problems = []
    if isinstance(path_or_dict, dict):
        data, origin = config.extend(path_or_dict, "<dict>", Path.cwd(), kind, problems)
        source = "<dict>"
    else:
        source = str(Path(path_or_dict).resolve())
        data, origin = config.read(Path(path_or_dict), kind, problems)
    if problems or data is None:
        raise ConfigError(problems)
    contact = data.get("contact")
    if isinstance(contact, dict):
        for key in ("wheel_profile", "rail_profile"):
            value = contact.get(key)
            if isinstance(value, str) and value:
                file = Path(origin.get(f"contact.{key}", source)).parent / Path(value).expanduser()
                if file.is_file() or value not in BUILTIN_PROFILES:
                    contact[key] = str(file.resolve())
    return data, origin, source


def resolved_parameters(path, kind: str) -> dict:
    """The mapping of a parameter file with the files it extends merged in (the file itself
    wins; profile files as absolute paths): what a result folder keeps of it."""
    return _read(path, kind)[0]


def _checked(data, origin, source, table, problems, *checks):
    """The checked mapping (tcsim.config.check), then ``checks(d, where, source, problems)``
    across keys; raises ConfigError with every problem."""
    d = config.check(table, data, origin, source, problems)
    for more in checks:
        more(d, lambda dotted: origin.get(dotted, source), source, problems)
    if problems:
        raise ConfigError(problems)
    return d


def _check_contact(d, where, source, problems):
    """The contact section's values together: the set-up and the profiles it names."""
    c = d["contact"]  # a value that is wrong or missing is None (its problem noted)
    gauge, back, s0 = (c.get(k) for k in ("gauge_m", "flange_back_m", "contact_distance_m"))
    if None not in (gauge, back) and not back < gauge:
        problems.append((config.blame(source, where, "contact.flange_back_m", "contact.gauge_m"),
                         "contact.flange_back_m",
                         f"must be below the gauge ({back} >= {gauge} m)"))
    if None not in (back, s0):
        expected = back + 2 * MEASURING_CIRCLE_FROM_BACK
        if abs(s0 - expected) > _CONTACT_DISTANCE_TOLERANCE:
            problems.append((config.blame(source, where, "contact.contact_distance_m",
                                          "contact.flange_back_m"), "contact.contact_distance_m",
                             f"{s0} m is not the flange-back distance + 2 x "
                             f"{1e3 * MEASURING_CIRCLE_FROM_BACK:g} mm = {expected:g} m (within "
                             f"{1e3 * _CONTACT_DISTANCE_TOLERANCE:g} mm)"))
    for key, kind in (("wheel_profile", "wheel"), ("rail_profile", "rail")):
        name = c.get(key)
        if name is None:
            continue
        if name not in BUILTIN_PROFILES and not Path(name).is_file():
            what = "is a folder, not a" if Path(name).is_dir() else "no such"
            problems.append((where(f"contact.{key}"), f"contact.{key}", f"{name}: {what} profile "
                             "file (a file is relative to the file naming it; built-in: "
                             f"{', '.join(BUILTIN_PROFILES)})"))
            continue
        try:
            named_profile(name, kind)
        except ValueError as exc:
            problems.append((where(f"contact.{key}"), f"contact.{key}", str(exc)))


def load_vehicle(path_or_dict) -> VehicleParameters:
    """Vehicle parameters from a YAML file (or an already parsed mapping); raises
    ConfigError with every problem found."""
    if isinstance(path_or_dict, VehicleParameters):
        return path_or_dict
    data, origin, source = _read(path_or_dict, "vehicle")
    bogies = "bogies" in data
    problems = []
    where = lambda dotted: origin.get(dotted, source)  # noqa: E731
    for key in _TWO_AXLE_ONLY if bogies else _BOGIE_ONLY:
        if key in data:
            why = ("the bogies' semi_wheelbase_m and pivot_semi_distance_m place the wheelsets"
                   if bogies else "a vehicle with a bogies section has a secondary suspension")
            problems.append((config.blame(source, where, key, "bogies"), key,
                             f"not allowed {'with' if bogies else 'without'} bogies ({why})"))
    drop = _TWO_AXLE_ONLY if bogies else _BOGIE_ONLY
    data = {k: v for k, v in data.items() if k not in drop}
    table = {k: v for k, v in VEHICLE.items() if k not in drop}
    d = _checked(data, origin, source, table, problems, _check_contact)
    b, w, p, c = d["body"], d["wheelset"], d["primary_suspension"], d["contact"]
    bogie = secondary = None
    semi_wheelbase = d.get("semi_wheelbase_m")
    if bogies:
        f, s = d["bogies"], d["secondary_suspension"]
        bogie = BogieParameters(
            frame_mass=f["frame_mass_kg"],
            frame_inertia=tuple(f["frame_inertia_kgm2"][k] for k in ("roll", "pitch", "yaw")),
            frame_height=f["frame_height_over_axle_m"],
            pivot_semi_distance=f["pivot_semi_distance_m"], semi_wheelbase=f["semi_wheelbase_m"])
        secondary = SecondaryParameters(
            stiffness=tuple(1e3 * s["stiffness_kN_per_m"][k] for k in _AXES),
            damping=tuple(1e3 * s["damping_kNs_per_m"][k] for k in _AXES),
            half_spacing=0.5 * s["lateral_spacing_m"], height=s["height_over_axle_m"],
            yaw_damping=1e3 * s["yaw_damper"]["damping_kNs_per_m"],
            yaw_half_spacing=0.5 * s["yaw_damper"]["lateral_spacing_m"],
            anti_roll=1e3 * s["anti_roll_bar_kNm_per_rad"],
            bump_clearance=s["bump_stop"]["clearance_m"],
            bump_stiffness=1e3 * s["bump_stop"]["stiffness_kN_per_m"])
        semi_wheelbase = bogie.pivot_semi_distance + bogie.semi_wheelbase
    return VehicleParameters(
        name=d["name"],
        body_mass=b["mass_kg"],
        body_inertia=tuple(b["inertia_kgm2"][k] for k in ("roll", "pitch", "yaw")),
        body_height=b["height_over_axle_m"],
        body_size=tuple(b["graphics_size_m"]),
        wheelset_mass=w["mass_kg"],
        wheelset_inertia=tuple(w["inertia_kgm2"][k] for k in ("roll", "spin", "yaw")),
        rolling_radius=w["rolling_radius_m"],
        semi_wheelbase=semi_wheelbase,
        suspension_stiffness=tuple(1e3 * p["stiffness_kN_per_m"][k] for k in _AXES),
        suspension_damping=tuple(1e3 * p["damping_kNs_per_m"][k] for k in _AXES),
        spring_half_spacing=0.5 * p["lateral_spacing_m"],
        wheel_profile=c["wheel_profile"],
        rail_profile=c["rail_profile"],
        rail_inclination=c["rail_inclination"],
        gauge=c["gauge_m"],
        flange_back=c["flange_back_m"],
        contact_distance=c["contact_distance_m"],
        friction=c["friction_coefficient"],
        shear_modulus=1e9 * c["shear_modulus_GPa"],
        poisson_ratio=c["poisson_ratio"],
        track_shift_alpha=d["running_safety"]["track_shift_alpha"],
        max_speed=(ms(d["service"]["max_speed_kmh"]) if d["service"]["max_speed_kmh"]
                   is not None else None),
        source=_source(origin, source),
        bogie=bogie, secondary=secondary,
    )


def _source(origin, source) -> str:
    """The file and, after it, the files it extends."""
    bases = [f for f in dict.fromkeys(origin.values()) if f != source]
    return source + (f" (extending {' -> '.join(reversed(bases))})" if bases else "")


def load_track(path_or_dict) -> TrackParameters:
    """Track parameters from a YAML file (or an already parsed mapping); raises ConfigError
    with every problem found."""
    if isinstance(path_or_dict, TrackParameters):
        return path_or_dict
    data, origin, source = _read(path_or_dict, "track")
    problems = []
    table = TRACK
    if data.get("type") == "rigid":
        where = lambda dotted: origin.get(dotted, source)  # noqa: E731
        for key in _FLEXIBLE_ONLY:
            if key in data:
                problems.append((config.blame(source, where, key, "type"), key, "not allowed "
                                 "for a rigid track (type: flexible has the track masses)"))
        data = {k: v for k, v in data.items() if k not in _FLEXIBLE_ONLY}
        table = {k: v for k, v in TRACK.items() if k not in _FLEXIBLE_ONLY}
    elif data.get("type") == "massless":
        table = MASSLESS_TRACK
    d = _checked(data, origin, source, table, problems)
    if d["type"] == "rigid":
        return TrackParameters(name=d["name"], rigid=True, source=_source(origin, source))
    v, lat = d["vertical"], d["lateral"]
    return TrackParameters(
        name=d["name"], rigid=False, massless=d["type"] == "massless",
        vertical_mass=v.get("mass_kg", 0.0), vertical_stiffness=1e3 * v["stiffness_kN_per_m"],
        vertical_damping=1e3 * v["damping_kNs_per_m"],
        lateral_mass=lat.get("mass_kg", 0.0), lateral_stiffness=1e3 * lat["stiffness_kN_per_m"],
        lateral_damping=1e3 * lat["damping_kNs_per_m"], spin=d.get("spin", "quasi_static"),
        rail_damper=d.get("rail_damper", "none"), source=_source(origin, source),
    )


def builtin(kind: str, name: str) -> Path:
    """Path of a parameter file shipped with tcsim: builtin("vehicle", "freight_2axle")."""
    path = builtin_file(kind, name)
    if path is None:
        raise ValueError(f"no built-in {kind} file {name!r} (there are: "
                         f"{', '.join(names(kind))})")
    return path
