// The animation: a wall, a coil spring, the sphere to scale in a tinted tank, an equilibrium line
// and a ruler. The tank, wall and ruler are drawn once; each frame draws the spring and spheres.

import { niceTicks, tickLabel } from "./axis.js";
import { LayeredCanvas } from "./canvas.js";
import { sampleEvery } from "./plot.js";
import { formatNumber, formatTick, localDecimal } from "./format.js";
import { fluidName, t } from "./i18n.js";

/** @import { Palette } from "./canvas.js" */

// Tints of well-known fluids [r, g, b, alpha]; other fluids get one derived from their properties.
/** @type {Record<string, [number, number, number, number]>} */
const TINTS = {
  water: [110, 175, 230, 0.38],
  water_37c: [110, 175, 230, 0.38],
  seawater: [60, 145, 185, 0.45],
  glycerin: [236, 214, 140, 0.5],
  blood: [150, 22, 36, 0.72],
  milk_whole: [246, 244, 236, 0.94],
  honey: [210, 135, 18, 0.75],
  corn_syrup: [232, 192, 96, 0.6],
  mercury: [168, 174, 186, 0.95],
  olive_oil: [176, 170, 40, 0.6],
  castor_oil: [228, 204, 112, 0.55],
  sae_10w_motor_oil: [180, 120, 36, 0.6],
  sae_30_motor_oil: [160, 100, 28, 0.66],
  sae_40_motor_oil: [146, 88, 24, 0.7],
  hydraulic_oil_iso_vg_46: [204, 156, 56, 0.55],
  silicone_oil_pdms_100cst: [206, 222, 236, 0.45],
  ethylene_glycol: [120, 200, 110, 0.45],
  propylene_glycol: [214, 218, 238, 0.42],
  sulfuric_acid_98: [226, 222, 190, 0.45],
  gasoline: [232, 204, 120, 0.4],
  kerosene: [200, 212, 232, 0.36],
  liquid_nitrogen: [200, 230, 255, 0.4],
  air: [205, 222, 240, 0.14],
  nitrogen: [205, 222, 240, 0.14],
  helium: [226, 232, 250, 0.1],
  carbon_dioxide: [205, 215, 230, 0.18],
};

/**
 * A tint for a fluid: the table's colour for a known id, else one from viscosity (hue) and density (opacity).
 * @param {{id: string, viscosity_pa_s?: number, density_kg_m3?: number} | null | undefined} fluid
 * @returns {[number, number, number, number]} [r, g, b, alpha]
 */
export function fluidTint(fluid) {
  const known = fluid && TINTS[fluid.id];
  if (known) return known;
  const eta = Math.max(fluid?.viscosity_pa_s ?? 1e-3, 1e-7);
  const rho = Math.max(fluid?.density_kg_m3 ?? 1000, 0);
  const t = Math.min(1, Math.max(0, (Math.log10(eta) + 5) / 7)); // 1e-5 .. 100 Pa s
  const hue = 205 - 170 * t; // blue (thin) to amber (thick)
  const [r, g, b] = hsl(hue, 0.55, 0.68 - 0.16 * t);
  const alpha = Math.min(0.85, 0.1 + 0.55 * (Math.log10(1 + rho) / Math.log10(1 + 2000)));
  return [r, g, b, alpha];
}

/**
 * @param {number} h
 * @param {number} s
 * @param {number} l
 * @returns {[number, number, number]}
 */
function hsl(h, s, l) {
  const k = (n) => (n + h / 30) % 12;
  const a = s * Math.min(l, 1 - l);
  const f = (n) => l - a * Math.max(-1, Math.min(k(n) - 3, Math.min(9 - k(n), 1)));
  return [Math.round(255 * f(0)), Math.round(255 * f(8)), Math.round(255 * f(4))];
}

/** @type {(rgb: number[], a: number) => string} */
const rgba = ([r, g, b], a) => `rgba(${r}, ${g}, ${b}, ${a})`;

/** Relative luminance of a tint laid over white, 0 (black) to 1 (white). */
function luminance([r, g, b, a]) {
  const over = (c) => (c * a + 255 * (1 - a)) / 255;
  return 0.2126 * over(r) + 0.7152 * over(g) + 0.0722 * over(b);
}

/**
 * A method as the scene draws it: its positions (and velocities, for the arrow) on the run's grid.
 * @typedef {object} SceneMethod
 * @property {string} name
 * @property {ArrayLike<number>} x
 * @property {ArrayLike<number>} [v]
 * @property {number} [every] the method keeps every `every`-th sample of the shared grid
 * @property {string} color
 * @property {boolean} scale whether it sets the drawing's scale (a diverged method does not)
 */
/**
 * The forces on the followed sphere, as the service sent them, and their arrows' scale [px per N].
 * @typedef {object} SceneForces
 * @property {ArrayLike<number>} spring
 * @property {ArrayLike<number>} drag
 * @property {number} scale
 * @property {{spring: string, drag: string}} colors
 */
/**
 * What the scene draws: see `setData`.
 * @typedef {object} SceneRun
 * @property {ArrayLike<number>} t
 * @property {number} radius
 * @property {any} fluid the request's fluid (its id, name and properties)
 * @property {string} ref the method the solid sphere follows
 * @property {number} [equilibrium]
 * @property {boolean} [vertical]
 * @property {number} [gravity]
 * @property {{kind: string, size: number} | null} [boundary] a tank or a side wall
 * @property {SceneMethod[]} methods
 * @property {number} [arrowScale] the velocity arrow's scale [px per m/s]
 * @property {SceneForces | null} [forces]
 */
/**
 * Where things are drawn, in CSS pixels of the (u, w) frame: set by `computeLayout` on each repaint of the static layer.
 * @typedef {object} SceneLayout
 * @property {boolean} vertical
 * @property {number} scale pixels per metre
 * @property {number} originPx where x = 0 is drawn
 * @property {number} wallPxX
 * @property {number} endPx
 * @property {number} length
 * @property {number} top
 * @property {number} bottom
 * @property {number} cy
 * @property {number} radiusPx
 * @property {number} tankH
 * @property {number} xEq
 * @property {number | null} sideWall
 */

// Geometry is drawn in a frame (u along the motion, w across it). Horizontal runs map it to the screen
// as is; vertical runs swap the axes, so the wall becomes a ceiling and x points down. Text is always
// drawn upright at the mapped point.
export class Scene extends LayeredCanvas {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {Palette} colors
   */
  constructor(canvas, colors) {
    super(canvas);
    this.colors = colors;
    /** @type {SceneRun | null} */
    this.run = null;
    this.sprite = document.createElement("canvas");
    /** @type {((ctx: CanvasRenderingContext2D) => void)[]} */
    this.overlays = []; // (ctx) => void: tools drawn over each frame (the ruler)
    this.showArrows = false;
    this.showForces = false;
    this.note = "";
    /** @type {SceneLayout | null} */
    this.layout = null;
    this.spherePx = NaN;
  }

  /**
   * run: {t, radius, fluid, ref, equilibrium, vertical, gravity, methods: [{name, x, color, scale}]}
   * @param {SceneRun} run
   */
  setData(run) {
    this.run = run;
    this.heldX = NaN;
    this.invalidate();
  }

  /**
   * @param {number} width
   * @param {number} height
   */
  computeLayout(width, height) {
    const run = /** @type {SceneRun} */ (this.run);
    const r = run.radius;
    const vertical = Boolean(run.vertical);
    const xEq = run.equilibrium ?? 0;
    let lo = Infinity;
    let hi = -Infinity;
    const scaled = run.methods.filter((m) => m.scale);
    for (const m of scaled.length ? scaled : run.methods) {
      for (let k = 0; k < m.x.length; k++) {
        const v = m.x[k];
        if (!Number.isFinite(v)) continue;
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
    }
    if (!Number.isFinite(lo)) {
      lo = xEq;
      hi = xEq;
    }
    lo = Math.min(lo, 0, xEq);
    hi = Math.max(hi, 0, xEq);
    const span = Math.max(hi - lo, r * 0.1, 1e-12);
    // Natural length of the drawn spring: at the most compressed point it keeps 40 % of it.
    const rest = Math.max(0.75 * span, -lo / 0.6, 1.2 * r);
    const minWallFace = -(rest + r);
    const end = hi + r + 0.1 * (hi + r - minWallFace);
    const length = vertical ? height : width;
    const breadth = vertical ? width : height;
    const band = vertical ? Math.min(breadth - 120, 240) : breadth - 76;
    let top = vertical ? Math.round((breadth - band) / 2) - 20 : 30;
    let bottom = top + band;
    let tankH = bottom - top;
    const wallPx = 26;
    const endPx = length - 10;
    let scale = (endPx - wallPx) / (end - minWallFace);
    let enlarged = false;
    if (2 * r * scale > 0.7 * tankH) scale = (0.7 * tankH) / (2 * r);
    // A tank or a side wall from the request: drawn to the same scale, the view shrunk if it must be.
    const boundary = run.boundary;
    /** @type {number | null} */
    let sideWall = null;
    if (boundary?.kind === "cylinder" && boundary.size > 0) {
      if (2 * boundary.size * scale > tankH) scale = tankH / (2 * boundary.size);
      const middle = (top + bottom) / 2;
      top = middle - boundary.size * scale;
      bottom = middle + boundary.size * scale;
      tankH = bottom - top;
    } else if (boundary?.kind === "wall" && boundary.size > 0) {
      if (boundary.size * scale > tankH / 2) scale = tankH / 2 / boundary.size;
      sideWall = (top + bottom) / 2 - boundary.size * scale;
    }
    // The far end of the motion sits at the far edge; the spring's drawn length fills the rest.
    const originPx = endPx - end * scale;
    let radiusPx = r * scale;
    if (radiusPx < 3) {
      radiusPx = 3;
      enlarged = true;
    }
    this.layout = { vertical, scale, originPx, wallPxX: wallPx, endPx, length, top, bottom, cy: (top + bottom) / 2, radiusPx, tankH, xEq, sideWall };
    this.note =
      (enlarged ? t("js.scene.enlarged") : t("js.scene.to_scale", { px: localDecimal((scale / 100).toPrecision(3)) })) +
      (vertical ? t("js.scene.vertical") : "") +
      (boundary?.kind === "cylinder" ? t("js.scene.cylinder") : "") +
      (boundary?.kind === "wall" ? t("js.scene.wall") : "");
    this.drawSprite(radiusPx);
  }

  /**
   * @param {number} radiusPx
   */
  drawSprite(radiusPx) {
    const dpr = this.dpr;
    const size = Math.ceil((radiusPx + 2) * 2 * dpr);
    this.sprite.width = size;
    this.sprite.height = size;
    const g = /** @type {CanvasRenderingContext2D} */ (this.sprite.getContext("2d"));
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    const c = size / dpr / 2;
    const grad = g.createRadialGradient(c - radiusPx * 0.35, c - radiusPx * 0.4, radiusPx * 0.1, c, c, radiusPx);
    grad.addColorStop(0, "#f4f6fa");
    grad.addColorStop(0.45, "#9aa4b5");
    grad.addColorStop(1, "#3a4252");
    g.fillStyle = grad;
    g.beginPath();
    g.arc(c, c, radiusPx, 0, Math.PI * 2);
    g.fill();
    g.lineWidth = 1;
    g.strokeStyle = "rgba(20, 26, 38, 0.7)";
    g.stroke();
  }

  /** @param {number} x */
  xpx(x) {
    return /** @type {SceneLayout} */ (this.layout).originPx + x * /** @type {SceneLayout} */ (this.layout).scale;
  }

  /**
   * The position x [m] along the motion at canvas point (px, py) [CSS px].
   * @param {number} px
   * @param {number} py
   * @returns {number}
   */
  positionAt(px, py) {
    const L = /** @type {SceneLayout} */ (this.layout);
    return ((L.vertical ? py : px) - L.originPx) / L.scale;
  }

  /**
   * Whether canvas point (px, py) is on the reference sphere (with room for a finger: a 44 px target at least).
   * @param {number} px
   * @param {number} py
   */
  hitsSphere(px, py) {
    const L = this.layout;
    if (!L || !Number.isFinite(this.spherePx)) return false;
    const [u, w] = L.vertical ? [py, px] : [px, py];
    return Math.hypot(u - this.spherePx, w - L.cy) <= Math.max(L.radiusPx + 4, 22);
  }

  /** The drawn tank's length [m]. */
  spanM() {
    const L = /** @type {SceneLayout} */ (this.layout);
    return (L.endPx - L.wallPxX) / L.scale;
  }

  /** The positions [m] the sphere can be held at inside the drawn tank (a radius clear of the wall and the far end). */
  heldRange() {
    const L = /** @type {SceneLayout} */ (this.layout);
    const r = L.radiusPx;
    return [this.positionAt(L.wallPxX + r + 4, L.wallPxX + r + 4), this.positionAt(L.endPx - r, L.endPx - r)];
  }

  /**
   * Draw the reference sphere held at x [m] (being dragged) instead of where the run has it; NaN lets go.
   * @param {number} x
   */
  hold(x) {
    this.heldX = x;
  }

  /**
   * Switch ctx into the (u, w) frame.
   * @param {CanvasRenderingContext2D} ctx
   */
  frameTransform(ctx) {
    if (/** @type {SceneLayout} */ (this.layout).vertical) ctx.transform(0, 1, 1, 0, 0, 0);
  }

  /** Upright text at frame point (u, w). */
  /**
   * @param {CanvasRenderingContext2D} ctx
   * @param {string} value
   * @param {number} u
   * @param {number} w
   * @param {CanvasTextAlign} align
   * @param {CanvasTextBaseline} baseline
   */
  text(ctx, value, u, w, align, baseline) {
    const [x, y] = /** @type {SceneLayout} */ (this.layout).vertical ? [w, u] : [u, w];
    ctx.save();
    ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    ctx.textAlign = align;
    ctx.textBaseline = baseline;
    ctx.fillText(value, x, y);
    ctx.restore();
  }

  /**
   * @override
   * @param {CanvasRenderingContext2D} ctx
   * @param {number} width
   * @param {number} height
   */
  draw(ctx, width, height) {
    const c = this.colors;
    ctx.fillStyle = c.paper;
    ctx.fillRect(0, 0, width, height);
    if (!this.run) {
      ctx.fillStyle = c.muted;
      ctx.font = `14px ${c.font}`;
      ctx.textAlign = "center";
      ctx.textBaseline = "middle";
      ctx.fillText(t("js.scene.empty"), width / 2, height / 2);
      return;
    }
    this.computeLayout(width, height);
    const L = /** @type {SceneLayout} */ (this.layout);
    const tint = fluidTint(this.run.fluid);
    this.dark = luminance(tint) < 0.45;
    ctx.save();
    this.frameTransform(ctx);

    // Tank of fluid, from the wall to the far edge.
    const tankLeft = L.wallPxX;
    const tankRight = L.length - 6;
    ctx.fillStyle = rgba(tint, tint[3]);
    ctx.fillRect(tankLeft, L.top, tankRight - tankLeft, L.bottom - L.top);
    ctx.strokeStyle = "#7d8799";
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(tankLeft, L.top);
    ctx.lineTo(tankRight, L.top);
    ctx.moveTo(tankLeft, L.bottom);
    ctx.lineTo(tankRight, L.bottom);
    ctx.lineTo(tankRight, L.top);
    ctx.stroke();
    if (L.sideWall !== null) {
      ctx.fillStyle = "#c9ced8";
      ctx.fillRect(tankLeft, L.sideWall - 6, tankRight - tankLeft, 6);
      ctx.strokeStyle = "#5f6b7e";
      ctx.beginPath();
      ctx.moveTo(tankLeft, L.sideWall);
      ctx.lineTo(tankRight, L.sideWall);
      ctx.stroke();
    }

    // Wall (a ceiling when vertical) with hatching.
    ctx.fillStyle = "#c9ced8";
    ctx.fillRect(L.wallPxX - 18, L.top - 12, 18, L.bottom - L.top + 24);
    ctx.save();
    ctx.beginPath();
    ctx.rect(L.wallPxX - 18, L.top - 12, 18, L.bottom - L.top + 24);
    ctx.clip();
    ctx.strokeStyle = "#8a93a3";
    ctx.lineWidth = 1;
    for (let y = L.top - 30; y < L.bottom + 30; y += 8) {
      ctx.beginPath();
      ctx.moveTo(L.wallPxX - 18, y + 18);
      ctx.lineTo(L.wallPxX, y);
      ctx.stroke();
    }
    ctx.restore();
    ctx.fillStyle = "#5b6475";
    ctx.fillRect(L.wallPxX - 2, L.top - 12, 2, L.bottom - L.top + 24);

    // Equilibrium line.
    const eq = Math.round(this.xpx(L.xEq)) + 0.5;
    ctx.strokeStyle = this.dark ? "#ffffff" : c.ink;
    ctx.lineWidth = 1;
    ctx.setLineDash([5, 4]);
    ctx.beginPath();
    ctx.moveTo(eq, L.top - 6);
    ctx.lineTo(eq, L.bottom + 4);
    ctx.stroke();
    ctx.setLineDash([]);

    // Ruler beside the tank, in metres from the spring's unloaded length.
    const leftM = (L.wallPxX - L.originPx) / L.scale;
    const rightM = (tankRight - L.originPx) / L.scale;
    const { ticks, step } = niceTicks(leftM, rightM, Math.max(4, Math.floor(L.length / 70)));
    const ry = L.bottom + 10;
    ctx.strokeStyle = c.axis;
    ctx.beginPath();
    ctx.moveTo(L.wallPxX, ry + 0.5);
    ctx.lineTo(tankRight, ry + 0.5);
    ctx.stroke();
    const minor = step / 5;
    ctx.beginPath();
    for (let v = Math.ceil(leftM / minor) * minor; v <= rightM; v += minor) {
      const x = Math.round(this.xpx(v)) + 0.5;
      ctx.moveTo(x, ry);
      ctx.lineTo(x, ry + 3);
    }
    for (const v of ticks) {
      const x = Math.round(this.xpx(v)) + 0.5;
      ctx.moveTo(x, ry);
      ctx.lineTo(x, ry + 7);
    }
    ctx.stroke();
    ctx.restore();

    // Upright labels.
    ctx.font = `11px ${c.font}`;
    ctx.fillStyle = c.muted;
    /** @type {[CanvasTextAlign, CanvasTextBaseline]} */
    const across = L.vertical ? ["left", "middle"] : ["center", "top"];
    for (const v of ticks) {
      const x = Math.round(this.xpx(v)) + 0.5;
      if (x > L.wallPxX + 12 && x < tankRight - 44) this.text(ctx, tickLabel(v, step), x, ry + 9, ...across);
    }
    ctx.fillStyle = c.ink;
    this.text(ctx, L.vertical ? "x [m] ↓" : "x [m]", tankRight, ry + 9, L.vertical ? "left" : "right", L.vertical ? "bottom" : "top");
    const eqText = L.xEq === 0 ? t("js.scene.equilibrium_zero") : t("js.scene.equilibrium", { x: formatNumber(L.xEq, 3) });
    ctx.fillStyle = L.vertical ? (this.dark ? "#ffffff" : c.ink) : c.muted;
    if (L.vertical) this.text(ctx, eqText, eq - 3, L.top + 6, "left", "bottom");
    else this.text(ctx, eqText, eq, L.top - 8, "center", "bottom");
    ctx.fillStyle = this.dark ? "#ffffff" : c.ink;
    this.text(ctx, fluidName(this.run.fluid), tankRight - 4, L.bottom - 6, "right", "bottom");
    if (L.vertical) {
      // Gravity arrow.
      const gx = width - 24;
      ctx.strokeStyle = c.ink;
      ctx.fillStyle = c.ink;
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.moveTo(gx, 14);
      ctx.lineTo(gx, 54);
      ctx.stroke();
      ctx.beginPath();
      ctx.moveTo(gx - 5, 48);
      ctx.lineTo(gx + 5, 48);
      ctx.lineTo(gx, 58);
      ctx.closePath();
      ctx.fill();
      ctx.textAlign = "right";
      ctx.textBaseline = "middle";
      ctx.fillText(`g = ${formatTick(/** @type {number} */ (this.run.gravity), 0.01)} m/s²`, gx - 8, 34);
    }
  }

  /**
   * Draw the moving parts at time grid interval i, fraction f; returns the reference sphere's x [m].
   * @param {CanvasRenderingContext2D} ctx
   * @param {number} i
   * @param {number} f
   * @returns {number}
   */
  frame(ctx, i, f) {
    if (!this.run || !this.layout) return NaN;
    const L = this.layout;
    const run = this.run;
    const minPx = L.wallPxX + 4;
    const maxPx = L.length - 10;
    let refX = NaN;
    /** @type {SceneMethod | null} */
    let ref = null; // the method the solid sphere follows
    ctx.save();
    this.frameTransform(ctx);
    // A ghosted sphere and a marker for every method; the reference sphere solid, with the spring.
    const held = Number.isFinite(this.heldX);
    for (const m of run.methods) {
      if (held && m.name !== run.ref) continue; // while the sphere is held, the methods have nothing to show
      const x = held ? /** @type {number} */ (this.heldX) : sampleEvery(m.x, i, f, m.every);
      if (m.name === run.ref) [refX, ref] = [x, m];
      if (!Number.isFinite(x)) continue;
      const px = Math.max(minPx, Math.min(maxPx, this.xpx(x)));
      ctx.fillStyle = m.color;
      ctx.beginPath();
      ctx.moveTo(px, L.top - 1);
      ctx.lineTo(px - 5, L.top - 9);
      ctx.lineTo(px + 5, L.top - 9);
      ctx.closePath();
      ctx.fill();
      if (m.name === run.ref) continue;
      ctx.globalAlpha = 0.3;
      ctx.beginPath();
      ctx.arc(px, L.cy, L.radiusPx, 0, Math.PI * 2);
      ctx.fill();
      ctx.globalAlpha = 1;
      ctx.strokeStyle = "rgba(255, 255, 255, 0.85)";
      ctx.lineWidth = 4;
      ctx.stroke();
      ctx.strokeStyle = m.color;
      ctx.lineWidth = 2;
      ctx.setLineDash([4, 3]);
      ctx.stroke();
      ctx.setLineDash([]);
    }
    if (Number.isFinite(refX)) {
      const px = this.xpx(refX);
      this.spring(ctx, L.wallPxX, px - L.radiusPx);
      const half = this.sprite.width / this.dpr / 2;
      ctx.drawImage(this.sprite, px - half, L.cy - half, half * 2, half * 2);
      this.spherePx = px;
      if (this.showArrows && !held && ref?.v) this.velocityArrow(ctx, px, sampleEvery(ref.v, i, f, ref.every) * (run.arrowScale ?? 0));
      if (this.showForces && !held && run.forces) this.forceArrows(ctx, px, i, f, ref?.every ?? 1);
    }
    ctx.restore();
    for (const overlay of this.overlays) overlay(ctx);
    return refX;
  }

  /**
   * The service's forces on the sphere as arrows above (the spring's) and below (the drag's) its centre.
   * @param {CanvasRenderingContext2D} ctx
   * @param {number} px
   * @param {number} i
   * @param {number} f
   * @param {number} every
   */
  forceArrows(ctx, px, i, f, every) {
    const { spring, drag, scale, colors } = /** @type {SceneForces} */ (/** @type {SceneRun} */ (this.run).forces);
    const r = /** @type {SceneLayout} */ (this.layout).radiusPx;
    const lengths = [sampleEvery(spring, i, f, every) * scale, sampleEvery(drag, i, f, every) * scale];
    this.arrow(ctx, px, /** @type {SceneLayout} */ (this.layout).cy - Math.min(r, 14) - 4, lengths[0], colors.spring);
    this.arrow(ctx, px, /** @type {SceneLayout} */ (this.layout).cy + Math.min(r, 14) + 4, lengths[1], colors.drag);
    this.canvas.dataset.forcePx = lengths.map((v) => (Number.isFinite(v) ? v.toFixed(2) : "")).join(",");
  }

  /**
   * The velocity arrow from the sphere's centre, `length` px along the motion (its sign the velocity's).
   * @param {CanvasRenderingContext2D} ctx
   * @param {number} px
   * @param {number} length
   */
  velocityArrow(ctx, px, length) {
    this.arrow(ctx, px, /** @type {SceneLayout} */ (this.layout).cy, length, this.colors.cursor);
    this.canvas.dataset.arrowPx = length.toFixed(2);
  }

  /**
   * An arrow from (px, y) `length` px along the motion.
   * @param {CanvasRenderingContext2D} ctx
   * @param {number} px
   * @param {number} y
   * @param {number} length
   * @param {string} colour
   */
  arrow(ctx, px, y, length, colour) {
    if (!(Math.abs(length) >= 2)) return;
    const tip = px + length;
    const head = Math.sign(length) * Math.min(8, Math.abs(length) / 2);
    ctx.strokeStyle = colour;
    ctx.fillStyle = colour;
    ctx.lineWidth = 3;
    ctx.beginPath();
    ctx.moveTo(px, y);
    ctx.lineTo(tip - head, y);
    ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(tip, y);
    ctx.lineTo(tip - head, y - 6);
    ctx.lineTo(tip - head, y + 6);
    ctx.closePath();
    ctx.fill();
  }

  /**
   * @param {CanvasRenderingContext2D} ctx
   * @param {number} from
   * @param {number} to
   */
  spring(ctx, from, to) {
    // A coil seen from the side: the back strand of each turn light, the front strand dark.
    const L = /** @type {SceneLayout} */ (this.layout);
    const length = to - from;
    const lead = Math.min(12, Math.max(2, length * 0.06));
    const coil = Math.max(0, length - 2 * lead);
    const turns = 12;
    const pitch = coil / turns;
    const amp = Math.min(15, L.tankH * 0.13, Math.max(5, L.radiusPx * 0.6));
    const cy = L.cy;
    const x0 = from + lead;
    const [front, back] = this.dark ? ["#f1f3f7", "#b9c0cc"] : ["#2f3644", "#a3abb9"];
    ctx.lineJoin = "round";
    ctx.lineCap = "round";
    // Back strands: bottom of turn j up to the top of turn j + 1 (the last one back to the axis).
    ctx.strokeStyle = back;
    ctx.lineWidth = 1.8;
    ctx.beginPath();
    for (let j = 0; j < turns; j++) {
      ctx.moveTo(x0 + (j + 0.5) * pitch, cy + amp);
      ctx.lineTo(x0 + (j + 1) * pitch, j === turns - 1 ? cy : cy - amp);
    }
    ctx.stroke();
    // Front strands (the first one from the axis) and the straight leads.
    ctx.strokeStyle = front;
    ctx.lineWidth = 2.4;
    ctx.beginPath();
    ctx.moveTo(from, cy);
    ctx.lineTo(x0, cy);
    ctx.quadraticCurveTo(x0 + 0.3 * pitch, cy + amp * 0.5, x0 + 0.5 * pitch, cy + amp);
    for (let j = 1; j < turns; j++) {
      ctx.moveTo(x0 + j * pitch, cy - amp);
      ctx.quadraticCurveTo(x0 + (j + 0.3) * pitch, cy, x0 + (j + 0.5) * pitch, cy + amp);
    }
    ctx.moveTo(x0 + coil, cy);
    ctx.lineTo(to, cy);
    ctx.stroke();
  }
}
