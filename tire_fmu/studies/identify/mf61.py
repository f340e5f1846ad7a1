"""The quantities of an MF 6.1 / MF-Swift property file that the ring model also has, evaluated from its coefficients.

Definitions of the Magic Formula 6.1 (Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, Sec. 4.3.2; the numbers
are the book's):

- (4.E1)  F_z0' = lambda_Fz0 F_z0                        (FNOMIN, LFZO)
- (4.E2a) df_z = (F_z - F_z0') / F_z0'
- (4.E2b) dp_i = (p_i - p_i0) / p_i0                      (INFLPRES, NOMPRES; INFLPRES defaults to NOMPRES)
- (4.E15) K_xkappa = F_z (p_Kx1 + p_Kx2 df_z) exp(p_Kx3 df_z) (1 + p_px1 dp_i + p_px2 dp_i^2) lambda_Kxkappa
- (4.E25) K_yalpha = p_Ky1 F_z0' (1 + p_py1 dp_i) (1 - p_Ky3 |gamma*|)
                     sin(p_Ky4 arctan(F_z / ((p_Ky2 + p_Ky5 gamma*^2) (1 + p_py2 dp_i) F_z0'))) zeta_3 lambda_Kyalpha
  at gamma = 0 (zeta_3 = 1 without turn slip).  MF-Tyre files carry p_Ky1 < 0 (F_y < 0 for alpha > 0 in their
  axis system); the ring's C_Falpha is the magnitude, so |K_yalpha| is compared.

Relaxation lengths.  MF 6.1 (Besselink, Schmeitz and Pacejka, Vehicle System Dynamics 48 Suppl. (2010), the
MF-Tyre/MF-Swift 6.1 model) takes them from the tire's overall stiffnesses, sigma_kappa = K_xkappa / C_x and
sigma_alpha = K_yalpha / C_y, with C_x = LONGITUDINAL_STIFFNESS (1 + PCFX1 df_z + PCFX2 df_z^2)(1 + PCFX3 dp_i)
and C_y likewise with PCFY1..3 (the single-contact-point transient model: the relaxation length is the slip
stiffness over the stiffness of the spring between rim and contact).  An MF 5.x / PAC2002 file gives them by
PTX / PTY instead: sigma_kappa = F_z (PTX1 + PTX2 df_z) exp(-PTX3 df_z) (R_0 / F_z0) lambda_sigma_kappa and
sigma_alpha = PTY1 sin(2 arctan(F_z / (PTY2 F_z0'))) R_0 lambda_Fz0 lambda_sigma_alpha (at gamma = 0); those are
used when LONGITUDINAL_STIFFNESS / LATERAL_STIFFNESS are absent.

Vertical stiffness.  MF 6.1's vertical force is F_z = (1 + PFZ1 dp_i)(q_Fz1 rho / R_0 + q_Fz2 (rho / R_0)^2) F_z0
(rho the deflection; speed and force terms left out), where q_Fz1 is chosen so that the tangent stiffness at
F_z0 is VERTICAL_STIFFNESS: at F_z = F_z0, x = rho/R_0 solves q_Fz1 x + q_Fz2 x^2 = 1, and dF_z/drho =
(F_z0/R_0)(q_Fz1 + 2 q_Fz2 x) = (F_z0/R_0) sqrt(q_Fz1^2 + 4 q_Fz2), so q_Fz1 = sqrt((C_z R_0/F_z0)^2 - 4 q_Fz2).
The file's stiffness at FNOMIN is therefore VERTICAL_STIFFNESS (1 + PFZ1 dp_i).
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

from ...parameters.tir import TirError, TirFile


@dataclass(frozen=True)
class MFFile:
    """The MF coefficients of a parsed ``.tir`` file, looked up by name with their defaults."""

    tir: TirFile

    def get(self, key: str, default: float | None = None, unit: str = "1") -> float:
        """The value of ``key`` in SI (any section); ``default`` if absent, else a :class:`TirError` that names
        the missing entry and a near spelling in the file."""
        e = self.tir.find(key)
        if e is not None:
            return self.tir.si(e, unit)
        if default is not None:
            return default
        close = difflib.get_close_matches(key, [k for _, k in self.tir.entries], n=1, cutoff=0.75)
        raise TirError(f"{self.tir.path}: the MF evaluation needs {key!r}, which the file does not have"
                       + (f"; did you mean {close[0]!r} (line {self.tir.find(close[0]).line})?" if close else ""))

    def has(self, key: str) -> bool:
        """Whether the file has ``key`` in any section."""
        return self.tir.find(key) is not None

    # ---- operating point --------------------------------------------------------------------------------------
    @property
    def fz0(self) -> float:
        """F_z0' = lambda_Fz0 F_z0 [N], Eq. (4.E1)."""
        return self.get("LFZO", 1.0) * self.get("FNOMIN", unit="N")

    def dfz(self, fz: float) -> float:
        """df_z, Eq. (4.E2a)."""
        return (fz - self.fz0) / self.fz0

    @property
    def dpi(self) -> float:
        """dp_i, Eq. (4.E2b), at the file's INFLPRES (default NOMPRES, i.e. 0)."""
        p0 = self.get("NOMPRES", unit="Pa")
        return (self.get("INFLPRES", p0, unit="Pa") - p0) / p0

    # ---- the quantities ---------------------------------------------------------------------------------------
    def slip_stiffness(self, fz: float) -> float:
        """K_xkappa [N] at load ``fz`` [N], gamma = 0, Eq. (4.E15)."""
        d, p = self.dfz(fz), self.dpi
        return (fz * (self.get("PKX1") + self.get("PKX2", 0.0) * d) * math.exp(self.get("PKX3", 0.0) * d)
                * (1 + self.get("PPX1", 0.0) * p + self.get("PPX2", 0.0) * p ** 2) * self.get("LKX", 1.0))

    def cornering_stiffness(self, fz: float) -> float:
        """|K_yalpha| [N/rad] at load ``fz`` [N], gamma = 0, Eq. (4.E25)."""
        p, fz0 = self.dpi, self.fz0
        arg = fz / ((self.get("PKY2") + 0.0) * (1 + self.get("PPY2", 0.0) * p) * fz0)
        k = (self.get("PKY1") * fz0 * (1 + self.get("PPY1", 0.0) * p)
             * math.sin(self.get("PKY4", 2.0) * math.atan(arg)) * self.get("LKY", 1.0))
        return abs(k)

    def vertical_stiffness(self) -> float:
        """Tangent vertical stiffness [N/m] at FNOMIN (module docstring): VERTICAL_STIFFNESS (1 + PFZ1 dp_i)."""
        return self.get("VERTICAL_STIFFNESS", unit="N/m") * (1 + self.get("PFZ1", 0.0) * self.dpi)

    def relaxation_lengths(self, fz: float) -> tuple[float, float]:
        """(sigma_kappa, sigma_alpha) [m] at load ``fz`` [N] (module docstring: MF 6.1, else PTX / PTY)."""
        d, p = self.dfz(fz), self.dpi
        if self.has("LONGITUDINAL_STIFFNESS") and self.has("LATERAL_STIFFNESS"):
            cx = (self.get("LONGITUDINAL_STIFFNESS", unit="N/m") * (1 + self.get("PCFX1", 0.0) * d
                  + self.get("PCFX2", 0.0) * d ** 2) * (1 + self.get("PCFX3", 0.0) * p))
            cy = (self.get("LATERAL_STIFFNESS", unit="N/m") * (1 + self.get("PCFY1", 0.0) * d
                  + self.get("PCFY2", 0.0) * d ** 2) * (1 + self.get("PCFY3", 0.0) * p))
            return self.slip_stiffness(fz) / cx, self.cornering_stiffness(fz) / cy
        r0 = self.get("UNLOADED_RADIUS", unit="m")
        fz_nom = self.get("FNOMIN", unit="N")
        s_k = (fz * (self.get("PTX1") + self.get("PTX2", 0.0) * d) * math.exp(-self.get("PTX3", 0.0) * d)
               * r0 / fz_nom * self.get("LSGKP", 1.0))
        s_a = (self.get("PTY1") * math.sin(2 * math.atan(fz / (self.get("PTY2") * self.fz0))) * r0
               * self.get("LFZO", 1.0) * self.get("LSGAL", 1.0))
        return s_k, abs(s_a)

    def structural(self) -> dict[str, float]:
        """The belt entries the file gives (SI): BELT_MASS, BELT_IXX, BELT_IYY, FREQ_LONG/LAT/YAW/WINDUP."""
        units = {"BELT_MASS": "kg", "BELT_IXX": "kg.m2", "BELT_IYY": "kg.m2", "FREQ_LONG": "Hz", "FREQ_LAT": "Hz",
                 "FREQ_YAW": "Hz", "FREQ_WINDUP": "Hz"}
        return {k: self.get(k, unit=u) for k, u in units.items() if self.has(k)}
