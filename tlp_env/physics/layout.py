"""Index constants shared by the Python set-up code and the numba kernels.

The kernels take flat float64/int64 parameter vectors instead of dataclasses (numba cannot
take our frozen dataclasses); this module names every slot once. Units are SI.
"""

# ---------------------------------------------------------------- float parameters (FP_*)
FP_SEG = 0  # nominal segment arc length h = l / (n_nodes - 1) [m]
FP_LENGTH = 1  # tendon length l [m]
FP_WET_WEIGHT = 2  # tendon effective weight per length w_e [N/m]
FP_RHO = 3  # water density [kg/m^3]
FP_G = 4  # gravity [m/s^2]
FP_DEPTH = 5  # water depth d [m]
FP_AWP = 6  # column water-plane area [m^2]
FP_IWP = 7  # water-plane second moment [m^4]
FP_VP = 8  # pontoon volume [m^3]
FP_ZP = 9  # pontoon centroid height above keel [m]
FP_MASS = 10  # hull mass [kg]
FP_ZG = 11  # CG height above keel [m]
FP_KPHI = 12  # pitch spring [N m/rad]
FP_LH = 13  # hull length [m]
FP_DH = 14  # column diameter [m]
FP_CD_HULL = 15
FP_CM_HULL = 16
FP_CD_TENDON = 17
FP_CM_TENDON = 18
FP_DO = 19  # tendon outer diameter [m]
FP_RHO_AIR = 20
FP_CD_WIND = 21
FP_RAMP = 22  # wave ramp duration [s]
FP_DT = 23  # time step [s]
FP_DRIFT_TAIL = 24  # mean wave drift force of the spectrum above the cut-off [N]
# 25-26: unused (the wind's speed, height and exponent moved to the FP_WP_* profile)
FP_ACT_TAU = 27  # tensioner lag time constant [s]
FP_ACT_RATE = 28  # tensioner rate limit [m/s]
FP_ACT_MIN = 29  # stroke lower limit [m]
FP_ACT_MAX = 30  # stroke upper limit [m]
FP_FK = 31  # 1.0: Froude-Krylov keel pressure, 0.0: quasi-static buoyancy
FP_PONTOON_MORISON = 32  # 1.0: pontoon wave inertia force
FP_LEV0 = 33  # stretched height of the lowest hull level [m]
FP_DLEV = 34  # spacing of hull levels [m]
FP_AO = 35  # tendon outer area [m^2]
FP_KIN_DT = 36  # kinematics evaluation interval [s]
FP_CURRENT_HULL = 37  # steady current at the hull's mid-draft [m/s] (current meter)
FP_Y_HULL_REF = 38  # hull surge where the wave tables put the hull's phase (static) [m]
# wind profile (tlp_env.sea.gusts.WindProfile) and topsides
FP_WP_KIND = 39  # 0: power law, 1: log law (loads.PROFILE_*)
FP_WP_UREF = 40  # profile reference speed [m/s]
FP_WP_ZREF = 41  # profile reference height [m]
FP_WP_SHAPE = 42  # power-law exponent or log-law coefficient [-]
FP_WP_ZFLOOR = 43  # height below which the profile is held [m]
FP_GUST_Z0 = 44  # lowest gust level z_0 [m] (tlp_env.sea.gusts.GustLevels)
FP_GUST_LN_RATIO = 45  # ln of the ratio of consecutive gust levels [-]
FP_GUST_LEVELS = 46  # number of gust levels [-]
FP_GUST_REF_LEVEL = 47  # index of the level at the reference height [-]
FP_WIND_REF = 48  # height of the reported wind speed above the water [m]
FP_TOP_COEF = 49  # 0.5 rho_air C_d A of the topsides [kg/m]
FP_TOP_ZETA = 50  # height of the topsides centre above the keel along the hull axis [m]
FP_GUST_DT = 51  # gust evaluation interval [s]
# slowly varying current (tlp_env.sea.current_variation)
FP_CUR_FROM = 52  # surface tidal current before the eddy ramp [m/s]
FP_CUR_TO = 53  # ... after it [m/s]
FP_CUR_START = 54  # ramp start [s]
FP_CUR_DUR = 55  # ramp duration [s]
FP_CUR_DT = 56  # interval of the Ornstein-Uhlenbeck knots [s]
FP_CUR_TF_MID = 57  # tidal profile factor at the hull's mid-draft [-]
FP_CUR_WP_MID = 58  # wind-driven current at the hull's mid-draft [m/s]
FP_CUR_WIND = 59  # wind-driven current at the surface [m/s]
FP_CURRENT_SURFACE = 60  # steady surface current at the hull [m/s]
FP_WIND_MEAN_REF = 61  # mean wind speed at the reference height [m/s]
FP_SIZE = 62

# ---------------------------------------------------------------- int parameters (IP_*)
IP_N = 0  # number of segments N (nodes 0..N)
IP_NLEV = 1  # hull levels
IP_KIN_EVERY = 2  # steps per kinematics interval
IP_NCOMP = 3  # wave components
IP_KIN_AT = 4  # 0: hull kinematics at the static position, 1: at the instantaneous surge
IP_NGUST = 5  # gust components (0: steady wind)
IP_GUST_EVERY = 6  # steps per gust interval
IP_CUR_VARIES = 7  # 1: the current varies in time (OU variation or eddy ramp)
IP_DRIFT = 8  # 1: wave drift force on the hull
IP_SIZE = 9

# ---------------------------------------------------------------- state scalars (ST_*)
ST_TIME = 0  # simulated time [s]
ST_STROKE = 1  # tensioner stroke [m] (tendon pulled in; > 0 raises tension)
ST_STROKE_CMD = 2  # commanded stroke [m]
ST_STEP = 3  # integer step counter (stored as float)
ST_KIN_INTERVAL = 4  # index of the kinematics interval held in the buffers (-1: none)
ST_STROKE_RATE = 5  # stroke rate [m/s]
ST_GUST_J = 6  # index of the gust interval held (-1: none)
ST_GUST_A = 7  # unused (the held gusts are in gust_cs, one per level)
ST_GUST_DA = 8  # unused
ST_GUST_B = 9  # unused
ST_GUST_DB = 10  # unused
ST_KIN_Y1 = 11  # hull surge of the first evaluation position of the interval [m]
ST_KIN_Y2 = 12  # ... of the second (kinematics_at = "instantaneous") [m]
ST_SIZE = 13

# ---------------------------------------------------------------- diagnostics (DG_*)
DG_L = 0  # projected tendon length L [m]
DG_P_TOP = 1  # vertical tension at the pin [N]
DG_T_TOP = 2  # axial tension at the top [N]
DG_T_BOTTOM = 3  # axial tension at the anchor [N]
DG_V_MIN = 4  # smallest vertical tension over the segments [N]
DG_ETA = 5  # wave elevation at the hull (ramped) [m]
DG_ETA_BUOY = 6  # elevation used for buoyancy [m]
DG_KEEL_DRY = 7  # 1 if the keel is out of the water
DG_DECK_WET = 8  # 1 if the deck is under water
DG_F_HULL = 9  # horizontal fluid + wind force on the hull [N]
DG_M_HULL = 10  # fluid + wind moment on the hull about the pin [N m]
DG_U_HULL = 11  # current + wave velocity at mid-draft of the hull [m/s]
DG_ENERGY = 12  # mechanical energy (kinetic + potential) [J]
DG_WIND_SPEED = 13  # wind speed at the reference height above the hull [m/s]
DG_WIND_FORCE = 14  # surge force of the wind on the hull (column + topsides) [N]
DG_CURRENT_SURFACE = 15  # surface current at the hull [m/s]
DG_CURRENT_HULL = 16  # current (without waves) at the hull's mid-draft [m/s]
DG_DRIFT_FORCE = 17  # wave drift force on the hull (Newman) [N]
DG_SIZE = 18

# Output columns: the rows of :data:`tlp_env.physics.quantities.QUANTITIES`, in order.

# ---------------------------------------------------------------- kernel status codes
STATUS_OK = 0
STATUS_NONFINITE = 1  # state became NaN/inf: integration stopped
STATUS_GEOMETRY = 2  # a segment turned horizontal (|dy| >= h): integration stopped

# event kinds
EV_SLACK = 0  # vertical tension <= 0 somewhere along the tendon
EV_KEEL_DRY = 1
EV_DECK_WET = 2
EV_NAMES = ("slack", "keel_out_of_water", "deck_under_water")

# ---------------------------------------------------------------- running extremes (EX_*)
# slots of SimState.extremes, kept by the integration loop over the steps since reset
EX_V_MIN = 0  # least vertical tension along the tendon [N]
EX_V_MIN_TIME = 1  # the time of EX_V_MIN [s]
EX_T_TOP_MAX = 2  # greatest axial top tension [N]
EX_SIZE = 3
