// vibro-design: design report template (Typst). Data: data.json, figures: *.svg, both
// written next to this file by vibro_design.report.build. Uses only Typst's embedded fonts
// and no package, so it compiles without a network.
#let d = json("data.json")
#let figs = d.figures
#let meta = d.meta

// PDF metadata: the design's name, the command line and the version (no date: the same
// inputs give the same file)
#set document(
  title: meta.title + " — " + meta.subtitle,
  author: "vibro-design " + meta.version,
  description: "vibro-design " + meta.version + " (model " + meta.model_version + "): "
    + meta.command + "; design: " + meta.subtitle,
  keywords: ("vibro-design", meta.subtitle),
  date: none,
)
#set page(
  paper: "a4",
  margin: (x: 2cm, top: 2cm, bottom: 2cm),
  numbering: "1 / 1",
  header: context {
    if counter(page).get().first() > 1 [
      #set text(8pt, fill: luma(90))
      vibro-design #meta.version — design report: #meta.subtitle#if meta.flag != "" [ — #meta.flag]
    ]
  },
)
#set text(font: "Libertinus Serif", size: 10pt, lang: "en")
#set par(justify: true)
#set heading(numbering: "1.")
#show heading.where(level: 1): set text(13pt)
#show raw: set text(font: "DejaVu Sans Mono", size: 8pt)
#set table(stroke: 0.4pt + luma(170), inset: (x: 5pt, y: 3.5pt))
#show table.cell.where(y: 0): set text(weight: "bold")
#show figure.caption: set text(9pt)
#show figure.caption: c => align(start, c)
#show table: set par(justify: false)

// a two-column table of (item, value) rows; bold only in its header (a table without one
// has no bold first row, which would read as a header that is not repeated on a new page)
#let kv(rows, a: "item", b: "value", head: none) = {
  show table.cell.where(y: 0): set text(weight: if head != none { "bold" } else { "regular" })
  table(
    columns: (auto, 1fr),
    ..if head != none { (table.header(..head.map(h => [#h])),) } else { () },
    ..rows.map(r => ([#r.at(a)], [#r.at(b)])).flatten(),
  )
}
// kept on one page: a short table or a sentence with its block
#let together(body) = block(breakable: false, width: 100%, body)
#let unavailable(sec) = block(
  fill: luma(240), inset: 8pt, radius: 3pt, width: 100%,
)[*Section unavailable:* #sec.reason.]

// ------------------------------------------------------------------------------ title
#align(center)[
  #text(18pt, weight: "bold")[#meta.title] \
  #v(2pt)
  #text(13pt)[#meta.subtitle] \
  #v(2pt)
  #text(9pt, fill: luma(80))[
    vibro-design #meta.version (model #meta.model_version) · design: #meta.design_source
  ]
]

#let warning(body) = block(
  fill: rgb("#fdecea"), stroke: 0.8pt + rgb("#c62828"), inset: 8pt, radius: 3pt, width: 100%,
)[#text(fill: rgb("#8e0000"))[#body]]
#if meta.note != "" { warning[*#meta.note*] }
#if meta.validity_note != "" { warning[*#meta.validity_note*] }

#let tr = d.range.translation
#let rot = d.range.rotation
#block(fill: luma(245), inset: 8pt, radius: 3pt, width: 100%)[
  *Summary.* Translation (any of 0°, 120°, 240°): #tr.summary. \
  Rotation: #rot.summary.
  #if meta.operating != "" [ \ Commanded speeds (the design's operating points): #meta.operating.]
]

#outline(depth: 1, indent: 1em)

// ------------------------------------------------------------------------ definitions
= Definitions
/ Operating speed ω: the common spin speed of the active motors [rpm here, rad/s inside].
/ Step: the net displacement per motor revolution in steady state [µm] (rotation [mrad]).
/ Average velocity: step × ω / 2π.
/ ω#sub[onset]: the lowest ω with a non-zero net step. It is not ω#sub[sl,min]: between the
  two the platform slides back and forth and goes nowhere (the forward and reverse slips cancel).
/ ω#sub[max]: (1 − margin) × the first of tipping, lift-off (a normal reaction reaching zero),
  the motor's speed limit and the end of the cycle model's validity; margin
  #meta.margin.
/ Speed: the average velocity at ω#sub[max].
/ Resolution: the net step at ω#sub[onset] + Δω, Δω = #meta.delta_omega
  (the speed-control precision): the smallest step that can be commanded reliably.

// ----------------------------------------------------------------- design & geometry
= Design parameters and geometry
#table(
  columns: (auto, auto, 1fr, auto),
  table.header([symbol], [value], [meaning], [from]),
  ..d.design.rows.map(r => ([#r.symbol], [#r.value], [#r.description], [#r.source])).flatten(),
)

#grid(
  columns: (1fr, 1fr),
  gutter: 10pt,
  figure(image(figs.base, width: 100%),
    caption: [The adopted geometry (top view, frame B). Supports A, B, C at the vertices;
      the imbalance force of motor i acts at its tip p#sub[i] = −2aH e#sub[i], along u#sub[i].]),
  [
    #kv(d.geometry.rows, head: ("geometry", "value"))
    #table(
      columns: (1fr, auto),
      table.header([command], [senses (D, E, F)]),
      ..d.geometry.commands.map(c => ([#c.command], [#c.senses])).flatten(),
    )
  ],
)
The paper's Fig. 4 is lost: the layout above is the one that keeps the threefold symmetry, gives
no yaw moment for a translation command and agrees with eqs. (10)–(13) and (21) together.
A motor with sense s turns its mass as θ#sub[i] = s ω t; reversing a command negates the senses.

// ------------------------------------------------------------------- operating range
= Operating range
#table(
  columns: (auto, 1fr, 1fr),
  table.header([], [translation (0°, 120°, 240° are equivalent)], [rotation]),
  ..tr.rows.zip(rot.rows).map(((a, b)) => ([#a.item], [#a.value], [#b.value])).flatten(),
)
#figure(image(figs.step_velocity, width: 100%),
  caption: [Net step and average velocity against the motor speed, translation (top) and
    rotation (bottom), from the per-cycle model. Shaded: the operating range
    ω#sub[onset] … ω#sub[max]\; grey: beyond the first limit, where the curves end (the
    model does not hold there)#if d.design.is_paper [; squares: the paper's published points
    (Sect. V–VI)]. Where there is no range, the panel says why (as
    `vibro-design range` does).])

// --------------------------------------------------------------------------- one cycle
= One cycle
#let ph = d.phase
At ω = #ph.omega (#ph.why), translation along +x: pattern *#ph.pattern*, #(ph.theta_text + ";")
net step #ph.step per cycle, average velocity #ph.velocity. #ph.note
#if ph.simulator.available [Checked by the #ph.simulator.text.]
#figure(image(figs.phase, width: 92%),
  caption: [One steady cycle, as in the paper's Fig. 7 (plot 3): the drive along the axis
    against the Coulomb limit ±μN(θ), the friction (equal and opposite to the drive while the
    platform sticks, saturated at the limit while it slides) and the velocity of the base
    (closed-form slip phases). θ₁: the forward slip starts; θ₂: it stops and the reverse slip
    starts; θ₃: the reverse slip stops.])

#if d.paper.available [
  == The paper's numbers
  #table(
    columns: (auto, auto, 1fr),
    table.header([claim], [paper], [this model]),
    ..d.paper.rows.map(r => ([#r.claim], [#r.paper], [#r.model])).flatten(),
  )
]

// ------------------------------------------------------------------------ optimisation
= Optimisation result
#let opt = d.optimisation
#if opt.available [
  #if opt.note != "" { warning[*#opt.note*] }
  #together(kv(opt.rows))
  #if opt.active.len() > 0 [
    *Active bounds and constraints.* Sensitivity: the relative gain of the objective per
    relative relaxation of the bound or constraint (from the multipliers; the pattern
    constraints per radian). Under each name, its key in the result's JSON.
    #table(
      columns: (30%, auto, 1fr, auto),
      table.header([bound or constraint], [kind], [meaning], [sensitivity]),
      ..opt.active.map(a => (
        [#a.label#if a.key != "" [ \ #text(7pt, fill: luma(90), raw(a.key))]], [#a.kind_text],
        [#a.meaning],
        [#a.sensitivity],
      )).flatten(),
    )
  ] else [No bound or constraint is active.]
  #if opt.bounds.len() > 0 [
    #together(table(
      columns: (auto, auto, auto, auto),
      table.header([variable], [lower], [result], [upper]),
      ..opt.bounds.map(b => ([#b.name], [#b.lower], [#b.value], [#b.upper])).flatten(),
    ))
  ]
] else [#unavailable(opt)]

// -------------------------------------------------------------------------------- front
= Pareto front
#let st = d.study
#if st.available [
  Study *#st.name* (#raw(st.folder)): #st.summary
  #figure(image(figs.front, width: 85%),
    caption: [Speed (maximise) against resolution (minimise) over the design space; the star
      marks the paper's design (Table 2, r = 2 mm) evaluated by the same model#if not d.design.is_paper [, the diamond this report's design (#d.design.name)].])
  #set text(8pt)
  #table(
    columns: st.header.len(),
    table.header(..st.header.map(h => [#h])),
    ..st.rows.flatten().map(c => [#c]),
  )
] else [#unavailable(st)]

// ------------------------------------------------------------------------------ control
= Open-loop control
#let ctl = d.control
#if ctl.available [
  The inverse map ω = f⁻¹(step) (eq. 22), margin #ctl.margin.
  #for r in ctl.ranges [- #r.mode: #r.text.
  ]
  #if ctl.rows.len() > 0 [
    #table(
      columns: (auto, auto, auto, auto),
      table.header([mode], [step], [motor speed], [check: cycle model's |step − target| / target]),
      ..ctl.rows.map(r => ([#r.mode], [#r.step], [#r.omega], [#r.check])).flatten(),
    )
  ]
] else [#unavailable(ctl)]

// --------------------------------------------------------------------------- robustness
= Robustness
#let rb = d.robustness
#if rb.available [
  Tolerances: #rb.tolerances, each uniform and independent; #rb.samples Monte Carlo samples
  per mode checked, through the cycle model at the commanded speed. A sample is feasible when
  it moves and no support unloads at its actual speed. The worst cases over the whole box are
  located by the cycle model (no sample can beat them); the worst speed is taken at the
  slowest actual speed, and exists only where every scenario works at the commanded speed.
  #for m in rb.modes [
    #together[
      == #m.mode
      #kv(m.rows)
    ]
  ]
  #for line in rb.not_checked [#line \
  ]
  #let hist(mode, caption) = {
    let h = rb.histograms.at(mode)
    if ("robust_" + mode) in figs and h.show {
      figure(image(figs.at("robust_" + mode), width: 88%), caption: caption)
    } else if h.note != "" [
      #upper(mode.first())#mode.slice(1), no histogram: #h.note
    ]
  }
  #hist("translation", [Translation: the average velocity of the feasible samples; dashed,
    the worst case over the box (where one exists); dotted, the nominal design's speed at the
    commanded speed.])
  #hist("rotation", [Rotation: the same.])
  #if rb.compare.len() > 0 [
    == Nominal against robust
    The optima of the default design space, each at its own commanded speed, checked under
    the same tolerances. #rb.price
    #table(
      columns: (auto, auto, auto, auto, auto, auto),
      table.header([optimum], [commanded], [nominal speed], [worst case (slowest actual speed)], [feasible], [rotation feasible]),
      ..rb.compare.map(c => ([#c.label#if c.note != "" [ (#c.note)]], ..c.cells.map(x => [#x]))).flatten(),
    )
  ]
] else [#unavailable(rb)]

// -------------------------------------------------------------------------- assumptions
= Assumptions
#for a in d.assumptions [- #a
]

// ---------------------------------------------------------------------------- reproduce
= How to reproduce
#let v = meta.versions
Command: #raw(meta.command, lang: "bash")

Versions: #v.pairs().map(p => p.at(0) + " " + p.at(1)).join(", ").

#together[
  The design file, with the commanded speeds and the tolerances of this report
  (#raw(meta.reproduce) reads it back to the same report#meta.reproduce_except):
  #raw(d.design.toml, block: true, lang: "toml")
]

// ------------------------------------------------------------------------------- errata
#let er = d.errata
#if er.available [
  #pagebreak()
  #set heading(numbering: "A.1", supplement: [Appendix])
  #counter(heading).update(0)
  = Errata of the paper
  Each of the paper's equations derived from first principles (sympy) and compared with the
  print, the verdict computed (the derived minus the printed form simplified to zero, or
  not): #er.counts.reproduced reproduced, #er.counts.differs differ,
  #er.counts.undetermined undetermined (the print leaves the form open). The numeric model
  follows the derivation; `vibro-design derive --json` lists the expressions.
  #set text(8pt)
  #set par(justify: false)
  #table(
    columns: (auto, 22%, auto, 1fr),
    table.header([eq.], [what], [verdict], [note]),
    ..er.rows.map(r => ([#r.equation], [#r.title], [#r.verdict], [#r.note])).flatten(),
  )
  #if er.claims.len() > 0 [
    == The paper's claims checked against the model
    #table(
      columns: (28%, auto, 1fr),
      table.header([claim], [verdict], [model; note]),
      ..er.claims.map(c => ([#c.claim], [#c.verdict], [#c.model. #text(fill: luma(70))[#c.note]])).flatten(),
    )
  ]
]
