// The gv decoder core: sequences kernels `affine`, `blend`, `idwt` and `stitch` over frame
// buffers in memory to reconstruct one frame (docs/bitstream.md §12), configured through the
// register map of docs/registers.md. The firmware parses the frame, entropy-decodes the three
// coefficient planes into memory, folds the affine constants, builds the stitch member list and
// picks the buffers (the reference-buffer rules of §13); the core does the per-sample work:
//
//   1. prediction: per enabled transform r, load its coefficient table into `affine` and map
//      frame AFFr_SRC into AFFr_DST; then, for B-frames, load the blend table and blend
//      BLEND_SRC0 and BLEND_SRC1 into BLEND_DST (in place is allowed);
//   2. per channel, every inverse level of `idwt` in place over the coefficient plane (columns,
//      then rows, coarse to fine, §5.4); the last row pass writes sat(PRED + residual) into REC
//      instead of writing coefficients back (§12.2);
//   3. per channel, `stitch` over the member list, in place in REC (§9).
//
// OPS.PRED_ONLY stops after step 1; OPS.ONE_CHAN does one channel, CHAN, through all three
// (its output beats, its table rows, its planes), so a memory that holds one coefficient plane
// and one prediction plane decodes a frame in three or six STARTs (docs/registers.md).
//
// Memory is reached through one read port (requests and in-order responses) and one write port
// with byte strobes, both valid/ready, of BeatBits-bit beats: 64 for external memory, 16 for the
// UP5K's SPRAM. The read and write generators speak in elements of the buffer formats
// (docs/registers.md: 16-bit samples, 32-bit coefficients and member entries, 64-bit table and
// weight words); an element narrower than a beat is a lane of it, a wider one several beats,
// assembled in one register (asm_q) on the way in and split on the way out. Two read streams
// share the read port, each with its own response queue and credit, so a slow stream (the
// prediction read by the last idwt pass, the member list) never blocks the other.
//
// Serial = 1 is the low-area configuration's choice: affine and blend through one serial engine
// (patch_serial.sv), several clocks per channel-sample, instead of one pipe each at one per clock.
`include "gv_assert.svh"

module gv_core #(
  parameter int unsigned MaxGrid = gv_reg_pkg::MaxGridDefault,  // largest grid side M (sample indices have 20 bits)
  parameter int unsigned PatchBits = gv_reg_pkg::PatchBitsDefault,  // up to 2^PatchBits patches
  parameter int unsigned RspDepth = 8,    // responses queued per read stream: full rate up to a latency of RspDepth / 2
  parameter bit          Serial = 1'b0,  // affine and blend in their low-area form (patch_serial.sv)
  parameter int unsigned AddrBits = 32,   // the memory is 2^AddrBits bytes (17 for the UP5K's 128 KiB SPRAM)
  parameter bit          CfgReadable = 1'b1,  // 0: the configuration registers read as 0 (CAPS.CFG_READABLE)
  parameter int unsigned BeatBits = 64,  // the memory port's beat: 64 or 16 bits (CAPS.BEAT)
  parameter bit          ChanOnly = 1'b0  // every START does one channel, OPS.ONE_CHAN (CAPS.CHAN_ONLY)
) (
  input  logic        clk_i,
  input  logic        rst_ni,
  // Register port (docs/registers.md): writes take effect at the clock edge; reads are combinational.
  input  logic        reg_we_i,
  input  logic [7:0]  reg_addr_i,
  input  logic [31:0] reg_wdata_i,
  output logic [31:0] reg_rdata_o,
  output logic        irq_o,           // STATUS.DONE
  // Memory read port: byte addresses of beats (aligned); responses in request order, never stalled.
  output logic        rd_req_valid_o,
  input  logic        rd_req_ready_i,
  output logic [AddrBits-1:0] rd_req_addr_o,
  input  logic        rd_rsp_valid_i,
  input  logic [BeatBits-1:0] rd_rsp_data_i,
  // Memory write port: byte strobes select the bytes of the aligned beat.
  output logic        wr_valid_o,
  input  logic        wr_ready_i,
  output logic [AddrBits-1:0] wr_addr_o,
  output logic [BeatBits-1:0] wr_data_o,
  output logic [BeatBits/8-1:0] wr_strb_o
);

  // The beat: Lanes16 16-bit lanes, ByteBits address bits within it. Narrow (16 bits): every
  // element but a sample takes several beats, counted by a sub-beat index (the generators' *_s_q).
  localparam int unsigned Lanes16 = BeatBits / 16;
  localparam int unsigned ByteBits = $clog2(BeatBits / 8);
  localparam bit          Narrow = BeatBits == 16;

  localparam int unsigned SampleWidth = 16;   // B <= 16
  localparam int unsigned CoefWidth = 24;     // B + 8, the idwt datapath (§5.3)
  // Widths from the parameters: a grid side, and an index that holds a sample of the largest
  // plane and a word of the largest coefficient table (12 words per patch).
  localparam int unsigned LenBits = $clog2(MaxGrid + 1);
  localparam int unsigned SampleIdxBits = $clog2(MaxGrid * MaxGrid + 1);
  localparam int unsigned TableIdxBits = $clog2(gv_reg_pkg::AffineWordsPerPatch * (1 << PatchBits) + 1);
  localparam int unsigned IdxBits = SampleIdxBits > TableIdxBits ? SampleIdxBits : TableIdxBits;
  localparam int unsigned CntBits = $clog2(RspDepth) + 2;

  // ------------------------------------------------------------------------------------------
  // Registers (gv_core_regs.sv): offsets, fields, ERROR bits and steps come from gv_reg_pkg,
  // generated from rtl/gv_core_regs.json (docs/registers.md).

  // The steps of a frame (STATUS.STEP), named locally.
  typedef gv_reg_pkg::step_e step_e;
  localparam step_e S_IDLE = gv_reg_pkg::STEP_IDLE, S_LOAD0 = gv_reg_pkg::STEP_LOAD0,
                    S_AFF0 = gv_reg_pkg::STEP_AFF0, S_LOAD1 = gv_reg_pkg::STEP_LOAD1,
                    S_AFF1 = gv_reg_pkg::STEP_AFF1, S_LOADB = gv_reg_pkg::STEP_LOADB,
                    S_BLEND = gv_reg_pkg::STEP_BLEND, S_IDWT = gv_reg_pkg::STEP_IDWT,
                    S_STITCH = gv_reg_pkg::STEP_STITCH, S_ABORT = gv_reg_pkg::STEP_ABORT;

  gv_reg_pkg::cfg_t                 cfg;     // the configuration registers (gv_core_regs)
  logic [2*gv_reg_pkg::GRID_M_W-1:0] area_all;  // m^2 samples per plane
  logic [IdxBits-1:0]               area;      // the same (START checked m <= MaxGrid)
  assign area = area_all[IdxBits-1:0];
  // START and what it finds wrong with the configuration, registered: the core acts on them a
  // clock after the write (the checks are a long path from the registers, and this keeps them
  // off the sequencer's). The registers count as busy in that clock, so no write slips between.
  logic [gv_reg_pkg::NumErrors-1:0] check_d, check_q;
  logic                             start_d, start_q, busy_write;
  step_e       step_q;
  logic        busy, done_q;
  logic [gv_reg_pkg::NumErrors-1:0] err_q;
  logic [31:0] cyc_q, cyc_pred_q, cyc_idwt_q, cyc_stitch_q;

  // Configuration fields.
  logic [LenBits-1:0] m;          // grid side
  logic [3:0]         levels;     // inverse levels to run
  logic [1:0]         filter;
  logic [4:0]         bit_depth;
  logic               aff0_en, aff0_local, aff1_en, aff1_local, blend_en, blend_local, recon_pred;
  logic               pred_only, one_chan;
  logic [4:0]         afrac, bfrac;
  logic [8:0]         count0, count1, bcount;
  // Inside the core, addresses are of beats: START checked that every address register is
  // 8-byte aligned (ERROR.ALIGN), and the bits above AddrBits are stored as 0 (gv_core_regs).
  localparam int unsigned WordBits = AddrBits - ByteBits;
  typedef logic [WordBits-1:0] waddr_t;
  /* verilator lint_off UNUSEDSIGNAL */
  function automatic waddr_t wa(input logic [31:0] a);
    wa = a[AddrBits-1:ByteBits];
  endfunction
  /* verilator lint_on UNUSEDSIGNAL */
  waddr_t             plane, cplane;  // plane strides, in beats
  logic [IdxBits-1:0] stitch_count;
  assign m            = cfg.grid.m[LenBits-1:0];  // START checked m <= MaxGrid
  assign levels       = cfg.grid.levels;
  assign filter       = cfg.grid.filter;
  assign bit_depth    = cfg.grid.bit_depth;
  assign aff0_en      = cfg.ops.aff0;
  assign aff0_local   = cfg.ops.aff0_local;
  assign aff1_en      = cfg.ops.aff1;
  assign aff1_local   = cfg.ops.aff1_local;
  assign blend_en     = cfg.ops.blend;
  assign blend_local  = cfg.ops.blend_local;
  assign recon_pred   = cfg.ops.recon_pred;
  assign pred_only    = cfg.ops.pred_only;
  assign one_chan     = ChanOnly || cfg.ops.one_chan;  // START refuses ChanOnly without it
  assign afrac        = cfg.frac.affine;
  assign bfrac        = cfg.frac.blend;
  assign count0       = cfg.counts.aff0;
  assign count1       = cfg.counts.aff1;
  assign bcount       = cfg.bcount.count;
  assign plane        = wa(cfg.plane);
  assign cplane       = wa(cfg.cplane);
  assign stitch_count = cfg.stitch_count[IdxBits-1:0];

  assign busy = step_q != S_IDLE;
  gv_core_regs #(
    .MaxGrid(MaxGrid), .PatchBits(PatchBits), .AddrBits(AddrBits), .Serial(Serial), .CfgReadable(CfgReadable),
    .BeatBits(BeatBits), .ChanOnly(ChanOnly)
  ) u_regs (
    .clk_i, .rst_ni, .reg_we_i, .reg_addr_i, .reg_wdata_i, .reg_rdata_o,
    .busy_i(busy || start_q), .done_i(done_q), .err_i(err_q), .step_i(step_q),
    .cyc_i(cyc_q), .cyc_pred_i(cyc_pred_q), .cyc_idwt_i(cyc_idwt_q), .cyc_stitch_i(cyc_stitch_q),
    .cfg_o(cfg), .area_o(area_all), .check_o(check_d), .start_o(start_d), .busy_write_o(busy_write),
    .buf_sel_i(buf_sel), .buf_addr_o(buf_addr)
  );
  assign irq_o = done_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      start_q <= 1'b0;
      check_q <= '0;
    end else begin
      start_q <= start_d && !busy;  // a START while busy is refused (ERROR.BUSY), as any write
      check_q <= check_d;
    end
  end

  // ------------------------------------------------------------------------------------------
  // Per-step state. init_q is the cycle after entering a step or pass (and fetching its buffers,
  // fetch_q), when counters reset; nothing streams while either holds (hold).
  logic               init_q, hold;
  logic [1:0]         chan_q;     // idwt and stitch: the channel
  logic [3:0]         lv_q;       // idwt: the level being synthesised (levels .. 1)
  logic               row_q;      // idwt: 0 column pass, 1 row pass
  logic               bypass, final_pass;
  // No inverse level: the coefficients are the residual. Registered, as a function of the
  // configuration only (written while idle, a clock before START takes effect).
  always_ff @(posedge clk_i) bypass <= levels == 4'd0;
  // The channels of a START: all three, or ONE_CHAN's CHAN (registered likewise).
  logic [1:0] ch_first_q, ch_last_q;
  always_ff @(posedge clk_i) begin
    ch_first_q <= one_chan ? cfg.ops.chan : 2'd0;
    ch_last_q  <= one_chan ? cfg.ops.chan : 2'd2;
  end
  // The last pass: the row pass of level 1, as fp_q tracks it beside lv_q and row_q (below), so no
  // compare of the level sits on the paths that depend on it.
  logic fp_q;
  assign final_pass = bypass || fp_q;

  // The level grid: g samples a side at stride st, so st * m between its rows. Registered: the
  // pass's level and direction change a clock before its walks start (init_q, hold), and the
  // shifts stay off the walks' paths.
  logic [LenBits-1:0] g;
  logic [IdxBits-1:0] line_step, elem_step;
  always_ff @(posedge clk_i) begin
    logic [IdxBits-1:0] st, stm;
    st        = IdxBits'(1) << (lv_q - 4'd1);
    stm       = IdxBits'(m) << (lv_q - 4'd1);
    g         <= final_pass ? m : ((m - 1'b1) >> (lv_q - 4'd1)) + 1'b1;
    line_step <= row_q ? stm : st;
    elem_step <= row_q ? st : stm;
  end

  // A pass over the level grid as a walk: g lines of g samples, sample k of line l at index pos;
  // lines start line_step apart, samples elem_step apart (no multiplier). The state packs
  // {line start, pos, k, l}; the reads and the writes back each walk it.
  localparam int unsigned WalkBits = 2 * IdxBits + 2 * LenBits;
  localparam int unsigned PosAt = 2 * LenBits;  // the state's fields: l, k, pos, line start
  function automatic logic [WalkBits-1:0] walk_next(input logic [WalkBits-1:0] w, input logic [LenBits-1:0] gg,
                                                     input logic [IdxBits-1:0] ls, input logic [IdxBits-1:0] es);
    logic [IdxBits-1:0] base, pos;
    logic [LenBits-1:0] k, l;
    {base, pos, k, l} = w;
    if (k == gg - 1'b1) begin
      base = base + ls;
      walk_next = {base, base, {LenBits{1'b0}}, l + 1'b1};
    end else begin
      walk_next = {base, pos + es, k + 1'b1, l};
    end
  endfunction

  // Buffers of this step, in beats. Each stream has a base register, loaded when a step or pass
  // starts (init_q) and moved from plane to plane in the sample-major passes, and adds a beat
  // offset from its counters: one adder for the base and one for the address per stream, not one
  // per buffer (docs/registers.md gives the buffers and their formats).
  waddr_t poff_q, coff_q;  // channel chan_q's plane: chan_q * PLANE and chan_q * CPLANE

  logic is_load, is_map, is_blend;
  assign is_load  = step_q == S_LOAD0 || step_q == S_LOAD1 || step_q == S_LOADB;
  assign is_map   = step_q == S_AFF0 || step_q == S_AFF1 || step_q == S_BLEND;  // sample-major passes
  assign is_blend = step_q == S_BLEND;
  logic map_global, skip_w;
  assign map_global = is_blend ? !blend_local : (step_q == S_AFF0 ? !aff0_local : !aff1_local);
  assign skip_w     = Serial && map_global;  // a global pass ignores the weights: Serial reads none

  // The step's four buffers: ws_a, stream A's (the table; source 0; the coefficients; for stitch
  // the reconstruction), ws_b, stream B's (source 1; the prediction; the member list), ws_w, the
  // weights, and ws_d, the write stream's (the destination; the coefficients, or in the last
  // pass the reconstruction; the reconstruction). CfgReadable = 1 takes them from the registers;
  // CfgReadable = 0 keeps the buffer registers in a memory (gv_core_regs) and fetches the four
  // before each step or pass (fetch_q, four clocks, one read each).
  localparam bit BufRam = !CfgReadable;
  function automatic logic [4:0] ws_reg(input step_e s, input logic [1:0] k, input logic fin);
    unique case (k)
      2'd0: unique case (s)
              S_LOAD0: ws_reg = 5'(gv_reg_pkg::R_AFF0_TAB);
              S_LOAD1: ws_reg = 5'(gv_reg_pkg::R_AFF1_TAB);
              S_LOADB: ws_reg = 5'(gv_reg_pkg::R_BLEND_TAB);
              S_AFF0:  ws_reg = 5'(gv_reg_pkg::R_AFF0_SRC);
              S_AFF1:  ws_reg = 5'(gv_reg_pkg::R_AFF1_SRC);
              S_BLEND: ws_reg = 5'(gv_reg_pkg::R_BLEND_SRC0);
              S_IDWT:  ws_reg = 5'(gv_reg_pkg::R_COEF);
              default: ws_reg = 5'(gv_reg_pkg::R_REC);
            endcase
      2'd1: ws_reg = s == S_BLEND ? 5'(gv_reg_pkg::R_BLEND_SRC1)
                   : (s == S_IDWT ? 5'(gv_reg_pkg::R_PRED) : 5'(gv_reg_pkg::R_STITCH_LIST));
      2'd2: ws_reg = 5'(gv_reg_pkg::R_WEIGHTS);
      default: unique case (s)
              S_AFF0:  ws_reg = 5'(gv_reg_pkg::R_AFF0_DST);
              S_AFF1:  ws_reg = 5'(gv_reg_pkg::R_AFF1_DST);
              S_BLEND: ws_reg = 5'(gv_reg_pkg::R_BLEND_DST);
              S_IDWT:  ws_reg = fin ? 5'(gv_reg_pkg::R_REC) : 5'(gv_reg_pkg::R_COEF);
              default: ws_reg = 5'(gv_reg_pkg::R_REC);
            endcase
    endcase
  endfunction
  waddr_t     ws_a, ws_b, ws_w, ws_d;
  logic       fetch_q;         // CfgReadable = 0: the step's buffers are being fetched
  logic [2:0] fk_q;            // the fetch's clock: reads ws 0..3, each a clock before it lands
  logic [3:0] buf_sel;
  waddr_t     buf_addr;
  assign buf_sel = 4'(ws_reg(step_q, fk_q[1:0], final_pass) - 5'(gv_reg_pkg::R_AFF0_SRC));
  if (BufRam) begin : g_ws_fetched
    waddr_t ws_q [4];
    always_ff @(posedge clk_i) begin
      if (fetch_q && fk_q != 3'd0) ws_q[fk_q[1:0] - 2'd1] <= buf_addr;
    end
    assign ws_a = ws_q[0];
    assign ws_b = ws_q[1];
    assign ws_w = ws_q[2];
    assign ws_d = ws_q[3];
    logic unused_cfg;  // the buffer registers read as 0 in cfg
    assign unused_cfg = ^{cfg.aff0_src, cfg.aff0_dst, cfg.aff0_tab, cfg.aff1_src, cfg.aff1_dst, cfg.aff1_tab,
                          cfg.blend_src0, cfg.blend_src1, cfg.blend_dst, cfg.blend_tab, cfg.weights, cfg.coef,
                          cfg.pred, cfg.rec, cfg.stitch_list};
  end else begin : g_ws_regs
    logic unused_buf;  // no memory to fetch from
    assign unused_buf = ^buf_addr;
    waddr_t src0_w, dst_w;
    assign src0_w = wa(step_q == S_AFF0 ? cfg.aff0_src : (step_q == S_AFF1 ? cfg.aff1_src : cfg.blend_src0));
    assign dst_w  = wa(step_q == S_AFF0 ? cfg.aff0_dst : (step_q == S_AFF1 ? cfg.aff1_dst : cfg.blend_dst));
    always_comb begin
      if (is_load) ws_a = wa(step_q == S_LOAD0 ? cfg.aff0_tab : (step_q == S_LOAD1 ? cfg.aff1_tab : cfg.blend_tab));
      else if (is_map) ws_a = src0_w;
      else ws_a = wa(step_q == S_IDWT ? cfg.coef : cfg.rec);
      ws_b = wa(is_blend ? cfg.blend_src1 : (step_q == S_IDWT ? cfg.pred : cfg.stitch_list));
      ws_w = wa(cfg.weights);
      ws_d = is_map ? dst_w : wa(step_q == S_IDWT && !final_pass ? cfg.coef : cfg.rec);
    end
  end

  // Words in a coefficient table: 12 per affine patch, 9 per blend patch (docs/registers.md);
  // with ONE_CHAN one channel's rows, 4 and 3.
  logic [IdxBits-1:0] table_words;
  always_comb begin
    logic [IdxBits-1:0] c;
    c = step_q == S_LOAD0 ? IdxBits'(count0) : (step_q == S_LOAD1 ? IdxBits'(count1) : IdxBits'(bcount));
    if (one_chan) table_words = step_q == S_LOADB ? (c << 1) + c : c << 2;
    else table_words = step_q == S_LOADB ? (c << 3) + c : (c << 3) + (c << 2);
  end
  // The load's words and last word, a clock behind step_q: a step's first request, and its end
  // (step_done), come after init_q.
  logic [IdxBits-1:0] tw_q, tw_last_q;
  always_ff @(posedge clk_i) begin
    tw_q      <= table_words;
    tw_last_q <= table_words - 1'b1;
  end

  logic [IdxBits-1:0] last_sample;  // area - 1
  assign last_sample = IdxBits'(area) - 1'b1;

  // ------------------------------------------------------------------------------------------
  // Read port: stream A (the step's main input) and stream B (prediction / member list).
  logic              a_req_valid, b_req_valid;
  waddr_t            a_req_addr, b_req_addr;
  logic [7:0]        a_req_tag;
  logic [CntBits-1:0] a_inflight_q, b_inflight_q;
  logic [$clog2(RspDepth):0] a_count, b_count;
  logic              a_credit, b_credit, a_go, b_go, rd_fire, a_fire, b_fire;
  assign a_credit = a_inflight_q + CntBits'(a_count) < CntBits'(RspDepth);
  assign b_credit = b_inflight_q + CntBits'(b_count) < CntBits'(RspDepth);
  // Stream B has priority, except over a request of stream A already on the port and not yet
  // taken: a request stays, unchanged, until the port takes it (ReadReq assertions below).
  logic a_hold_q;
  assign b_go = b_req_valid && b_credit && !a_hold_q;
  assign a_go = a_req_valid && a_credit && !b_go;
  assign rd_req_valid_o = a_go || b_go;
  assign rd_req_addr_o  = {b_go ? b_req_addr : a_req_addr, ByteBits'(0)};
  assign rd_fire = rd_req_valid_o && rd_req_ready_i;
  assign a_fire  = rd_fire && !b_go;
  assign b_fire  = rd_fire && b_go;

  logic       unused_pend_full, unused_a_full, unused_b_full;
  logic [$clog2(2 * RspDepth):0] unused_pend_count;
  logic [5:0] unused_mem_count;
  logic       flush_q;  // clears the queues and kernels after an aborted frame
  logic [8:0] pend_head;
  logic       pend_empty;
  fifo_sync #(.Width(9), .Depth(2 * RspDepth)) u_pending (
    .clk_i, .rst_ni, .clr_i(flush_q),
    .push_i(rd_fire), .data_i({b_go, a_req_tag}),
    .pop_i(rd_rsp_valid_i), .data_o(pend_head), .empty_o(pend_empty), .full_o(unused_pend_full),
    .count_o(unused_pend_count)
  );

  logic [BeatBits+7:0] a_head;
  logic [BeatBits-1:0] b_head;
  logic                a_empty, b_empty, a_pop, b_pop;
  fifo_sync #(.Width(BeatBits + 8), .Depth(RspDepth)) u_rsp_a (
    .clk_i, .rst_ni, .clr_i(flush_q),
    .push_i(rd_rsp_valid_i && !pend_head[8]), .data_i({pend_head[7:0], rd_rsp_data_i}),
    .pop_i(a_pop), .data_o(a_head), .empty_o(a_empty), .full_o(unused_a_full), .count_o(a_count)
  );
  fifo_sync #(.Width(BeatBits), .Depth(RspDepth)) u_rsp_b (
    .clk_i, .rst_ni, .clr_i(flush_q),
    .push_i(rd_rsp_valid_i && pend_head[8]), .data_i(rd_rsp_data_i),
    .pop_i(b_pop), .data_o(b_head), .empty_o(b_empty), .full_o(unused_b_full), .count_o(b_count)
  );

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      a_inflight_q <= '0;
      b_inflight_q <= '0;
      a_hold_q     <= 1'b0;
    end else begin
      a_hold_q     <= a_go && !rd_req_ready_i;
      a_inflight_q <= a_inflight_q + CntBits'(a_fire) - CntBits'(rd_rsp_valid_i && !pend_head[8]);
      b_inflight_q <= b_inflight_q + CntBits'(b_fire) - CntBits'(rd_rsp_valid_i && pend_head[8]);
    end
  end

  logic [7:0]          a_tag;
  logic [BeatBits-1:0] a_data;
  assign a_tag  = a_head[BeatBits +: 8];
  assign a_data = a_head[BeatBits-1:0];

  // Narrow: the assembly register of the elements wider than a beat, shifted in a beat at a time
  // (the head's lower beats popped into it): a table word's first three beats (load), a weight
  // word's (sample-major passes), a coefficient's low beat (idwt), a member entry's (stitch, from
  // stream B). The element is complete when its last beat is at the head: {head, asm_q}, or
  // {head, asm_q[47:32]} for a two-beat element.
  logic        asm_in;  // a lower beat is popped into asm_q
  logic [47:0] asm_q;
  if (Narrow) begin : g_asm
    always_ff @(posedge clk_i) begin
      if (asm_in) asm_q <= {step_q == S_STITCH ? b_head[15:0] : a_data[15:0], asm_q[47:16]};
    end
  end else begin : g_no_asm
    assign asm_q = '0;
    logic unused_asm;
    assign unused_asm = asm_in;
  end
  // The 64-bit element completed by the head (a table or weight word), and the beats as 64 bits.
  logic [63:0] word64, a_word, b_word;
  assign a_word = 64'(a_data);
  assign b_word = 64'(b_head);
  assign word64 = Narrow ? {a_data[15:0], asm_q} : a_word;
  // Narrow: the head is a lower beat of its element (tag bit 5; stitch's tags are single beats).
  logic a_more;
  assign a_more = Narrow && step_q != S_STITCH && a_tag[5];

  // ------------------------------------------------------------------------------------------
  // Kernels.
  localparam int unsigned WeightBits = gv_reg_pkg::WEIGHT_W1_W;

  // Sample records of the sample-major passes: up to six samples (affine: x0..x2 of the
  // source; blend: three of each source) and the packed weights, held for three channel beats.
  // The fast core (Serial = 0, 64-bit beats) reads each source word once per four samples;
  // Serial = 1 (several clocks per channel-sample) or a 16-bit beat reads every sample's own
  // (PerSample). The fast kernels take a record's samples from registers (g_fast), the serial
  // engine from a memory of records (g_serial).
  localparam bit PerSample = Serial || Narrow;
  logic                   rec_valid_q;
  logic                   smp_pop;   // a source sample's word leaves the queue
  logic                   rec_take;  // the word completing a record leaves it: the record is valid
  logic                   rec_free, rec_last;
  logic [63:0]            rec_w_q;
  logic [1:0]             beat_q;
  logic [4*PatchBits-1:0] rec_patch;
  logic [4*WeightBits-1:0] rec_weight;
  // The weight word: WEIGHT (64 bits) or, on a 16-bit port, WEIGHT48 ({head, asm_q[47:16]}: its
  // three beats), whose 4-bit patch fields bound PatchBits.
  logic [63:0] w_word;
  assign w_word = Narrow ? 64'({a_data[15:0], asm_q[47:16]}) : word64;
  if (Narrow && PatchBits > gv_reg_pkg::WEIGHT48_PATCH0_W) begin : g_patch_bits_check
    $error("gv_core: a 16-bit port's WEIGHT48 words name at most 2^%0d patches", gv_reg_pkg::WEIGHT48_PATCH0_W);
  end
  localparam int unsigned WW1 = Narrow ? gv_reg_pkg::WEIGHT48_W1_LSB : gv_reg_pkg::WEIGHT_W1_LSB;
  localparam int unsigned WW2 = Narrow ? gv_reg_pkg::WEIGHT48_W2_LSB : gv_reg_pkg::WEIGHT_W2_LSB;
  localparam int unsigned WW3 = Narrow ? gv_reg_pkg::WEIGHT48_W3_LSB : gv_reg_pkg::WEIGHT_W3_LSB;
  localparam int unsigned WP0 = Narrow ? gv_reg_pkg::WEIGHT48_PATCH0_LSB : gv_reg_pkg::WEIGHT_PATCH0_LSB;
  localparam int unsigned WPW = Narrow ? gv_reg_pkg::WEIGHT48_PATCH0_W : gv_reg_pkg::WEIGHT_PATCH0_W;
  always_comb begin
    logic [WeightBits-1:0] w1, w2, w3;
    w1 = rec_w_q[WW1 +: WeightBits];
    w2 = rec_w_q[WW2 +: WeightBits];
    w3 = rec_w_q[WW3 +: WeightBits];
    for (int k = 0; k < 4; k++)
      rec_patch[k*PatchBits +: PatchBits] = rec_w_q[WP0 + WPW*k +: PatchBits];
    rec_weight = {w3, w2, w1, WeightBits'(256) - w1 - w2 - w3};  // the four weights sum to 256 (§8.3)
  end

  function automatic logic [SampleWidth-1:0] lane16(input logic [63:0] w, input logic [1:0] l);
    lane16 = Narrow ? w[15:0] : w[16*l +: 16];
  endfunction

  logic                          aff_in_valid, aff_in_ready, aff_out_valid, aff_out_ready;
  logic signed [SampleWidth-1:0] aff_out;
  logic                          coef_we_aff, coef_we_blend;
  logic [PatchBits-1:0]          ld_patch_q;
  logic [1:0]                    ld_chan_q, ld_sel_q;
  assign aff_in_valid = (step_q == S_AFF0 || step_q == S_AFF1) && rec_valid_q;
  logic                          bl_in_valid, bl_in_ready, bl_out_valid, bl_out_ready;
  logic signed [SampleWidth-1:0] bl_out;
  assign bl_in_valid = is_blend && rec_valid_q;

  // Serial = 0: the kernels as they are, one channel-sample per clock each. Serial = 1: their
  // low-area form, one engine (patch_serial.sv) for both: affine and blend passes never overlap,
  // and each loads its table before it runs, so they share the engine, its table memory and its
  // three multipliers (both tables' words sign-extended into the 48-bit rows).
  if (Serial) begin : g_serial
    localparam int unsigned AccWidth = 48;
    logic                          map_in_ready, map_out_valid;
    logic signed [SampleWidth-1:0] map_out;
    // The records' samples, in a memory (EBR) of four slots: record r (ca_i_q when its words
    // arrive) in slot r mod 4, sample j at {slot, j}. The engine reads a beat's operands as it
    // issues its terms, from the slot of the record whose beat it took (eslot_q). Record r + 2's
    // samples may arrive while the engine still issues record r's last beat (record r + 1 became
    // valid when that beat was taken), record r + 4's only after record r + 1's beats were taken,
    // so no slot is written while it is read.
    (* no_rw_check *) logic [SampleWidth-1:0] rec_mem [32];
    logic [1:0]             rslot_q, eslot_q;  // the slot of the valid record, of the engine's beat
    logic                   x_re;
    logic [1:0]             x_term, x_chan;
    logic [2:0]             x_j;               // the term's sample in the record
    logic [SampleWidth-1:0] x_q;
    assign x_j = !is_blend ? 3'(x_term) : (x_term[0] ? 3'd3 + 3'(x_chan) : 3'(x_chan));
    always_ff @(posedge clk_i) begin
      if (smp_pop) rec_mem[{ca_i_q[1:0], a_tag[2:0]}] <= lane16(a_word, a_tag[4:3]);
      if (x_re) x_q <= rec_mem[{eslot_q, x_j}];
      if (rec_take) rslot_q <= ca_i_q[1:0];
      if (map_fire) eslot_q <= rslot_q;
    end
    patch_serial #(
      .SampleWidth(SampleWidth),
      .PatchBits  (PatchBits),
      .WeightBits (WeightBits),
      .Terms      (3),
      .CoefWidth  (48),
      .AccWidth   (AccWidth),
      .XMem       (1'b1)
    ) u_map (
      .clk_i,
      .rst_ni      (rst_ni && !flush_q),
      .frac_i      (is_blend ? bfrac : afrac),
      .bit_depth_i (bit_depth),
      .terms_i     (is_blend ? 2'd2 : 2'd3),
      .global_i    (map_global),
      .coef_we_i   (coef_we_aff || coef_we_blend),
      .coef_patch_i(ld_patch_q),
      .coef_chan_i (ld_chan_q),
      .coef_sel_i  (ld_sel_q),
      .coef_data_i (word64[47:0]),  // both tables' words are sign-extended: their low 48 bits
      .in_valid_i  (aff_in_valid || bl_in_valid),
      .in_ready_o  (map_in_ready),
      .in_chan_i   (beat_q),
      .in_x_i      ('0),
      .x_re_o      (x_re),
      .x_term_o    (x_term),
      .x_chan_o    (x_chan),
      .x_i         (x_q),
      .in_patch_i  (rec_patch),
      .in_weight_i (rec_weight),
      .out_valid_o (map_out_valid),
      .out_ready_i (aff_out_ready || bl_out_ready),
      .out_data_o  (map_out)
    );
    assign aff_in_ready  = map_in_ready;
    assign bl_in_ready   = map_in_ready;
    assign aff_out_valid = !is_blend && map_out_valid;
    assign bl_out_valid  = is_blend && map_out_valid;
    assign aff_out       = map_out;
    assign bl_out        = map_out;
    // Affine's and blend's b_c fit the 48-bit rows (affine.sv, blend.sv): the upper bits of
    // their words only extend their sign.
    `GV_ASSERT(BiasFits, !((coef_we_aff && ld_sel_q == 2'd3) || (coef_we_blend && ld_sel_q == 2'd2)) ||
                         word64[63:47] == '0 || word64[63:47] == '1)
  end else begin : g_fast
    // The record in registers: xw_q (64-bit beats: each source plane's current four-sample word)
    // or nx_x_q (16-bit beats: the next record's samples), and rec_x_q the record in the kernels.
    logic [63:0]            xw_q [6];
    logic [SampleWidth-1:0] nx_x_q [6];
    logic [SampleWidth-1:0] rec_x_q [6];
    always_ff @(posedge clk_i) begin
      if (smp_pop) begin
        if (PerSample) nx_x_q[a_tag[2:0]] <= lane16(a_word, a_tag[4:3]);
        else xw_q[a_tag[2:0]] <= a_word;
      end
      if (rec_take)
        for (int k = 0; k < 6; k++)  // 16-bit beats: the word completing a global record is its last sample
          rec_x_q[k] <= !PerSample ? lane16(xw_q[k], ca_i_q[1:0])
                      : (a_tag[2:0] == 3'(k) ? lane16(a_word, a_tag[4:3]) : nx_x_q[k]);
    end
    affine #(.SampleWidth(SampleWidth), .PatchBits(PatchBits), .WeightBits(WeightBits), .Serial(Serial)) u_affine (
      .clk_i, .rst_ni(rst_ni && !flush_q),
      .frac_i(afrac), .bit_depth_i(bit_depth),
      .global_i(step_q == S_AFF0 ? !aff0_local : !aff1_local),
      .coef_we_i(coef_we_aff), .coef_patch_i(ld_patch_q), .coef_chan_i(ld_chan_q), .coef_sel_i(ld_sel_q),
      .coef_data_i(word64),
      .in_valid_i(aff_in_valid), .in_ready_o(aff_in_ready), .in_chan_i(beat_q),
      .in_x0_i(rec_x_q[0]), .in_x1_i(rec_x_q[1]), .in_x2_i(rec_x_q[2]),
      .in_patch_i(rec_patch), .in_weight_i(rec_weight),
      .out_valid_o(aff_out_valid), .out_ready_i(aff_out_ready), .out_data_o(aff_out)
    );
    blend #(.SampleWidth(SampleWidth), .PatchBits(PatchBits), .WeightBits(WeightBits), .Serial(Serial)) u_blend (
      .clk_i, .rst_ni(rst_ni && !flush_q),
      .frac_i(bfrac), .bit_depth_i(bit_depth), .global_i(!blend_local),
      .coef_we_i(coef_we_blend), .coef_patch_i(ld_patch_q), .coef_chan_i(ld_chan_q), .coef_sel_i(ld_sel_q),
      .coef_data_i(word64),
      .in_valid_i(bl_in_valid), .in_ready_o(bl_in_ready), .in_chan_i(beat_q),
      .in_p0_i(rec_x_q[3'(beat_q)]), .in_p1_i(rec_x_q[3'd3 + 3'(beat_q)]),
      .in_patch_i(rec_patch), .in_weight_i(rec_weight),
      .out_valid_o(bl_out_valid), .out_ready_i(bl_out_ready), .out_data_o(bl_out)
    );
  end

  logic                        map_fire;  // a channel beat enters affine or blend
  assign map_fire = (aff_in_valid && aff_in_ready) || (bl_in_valid && bl_in_ready);

  // idwt: the coefficient at the head. 64-bit beats: its lane of the word; single coefficients
  // carry their lane in tag bit 0, the last pass reads whole words, two coefficients (tag bit 1)
  // but the last of an odd plane. 16-bit beats: the high beat, after the low one went to asm_q.
  logic                        pair_lane_q;
  logic                        cw_lane;
  logic signed [CoefWidth-1:0] cw_coef;
  logic                        cw_last;  // this coefficient finishes the head word
  assign cw_lane = final_pass ? pair_lane_q : a_tag[0];
  assign cw_coef = Narrow ? {a_data[CoefWidth-17:0], asm_q[47:32]}
                 : (cw_lane ? a_word[32 +: CoefWidth] : a_word[CoefWidth-1:0]);
  assign cw_last = !final_pass || !a_tag[1] || pair_lane_q;

  logic                        eng_in_valid, eng_in_ready, eng_out_valid, eng_out_ready;
  logic signed [CoefWidth-1:0] eng_out;
  assign eng_in_valid = step_q == S_IDWT && !bypass && !a_empty && !a_more && !hold;
  // Serial = 1: idwt's low-area form (idwt_serial.sv), about half a sample per clock, which the
  // single memory port of the low-area core (a read and a write per sample) never outruns.
  if (Serial) begin : g_idwt_serial
    idwt_serial #(.DataWidth(CoefWidth), .LenBits(LenBits)) u_idwt (
      .clk_i, .rst_ni(rst_ni && !flush_q),
      .filter_i(filter), .bit_depth_i(bit_depth), .len_i(g),
      .in_valid_i(eng_in_valid), .in_ready_o(eng_in_ready), .in_data_i(cw_coef),
      .out_valid_o(eng_out_valid), .out_ready_i(eng_out_ready), .out_data_o(eng_out)
    );
  end else begin : g_idwt
    idwt #(.DataWidth(CoefWidth), .LenBits(LenBits)) u_idwt (
      .clk_i, .rst_ni(rst_ni && !flush_q),
      .filter_i(filter), .bit_depth_i(bit_depth), .len_i(g),
      .in_valid_i(eng_in_valid), .in_ready_o(eng_in_ready), .in_data_i(cw_coef),
      .out_valid_o(eng_out_valid), .out_ready_i(eng_out_ready), .out_data_o(eng_out)
    );
  end

  logic                          st_in_valid, st_in_ready, st_out_valid, st_out_ready;
  logic signed [SampleWidth-1:0] st_out;
  logic [4:0]                    st_out_count;
  assign st_in_valid = step_q == S_STITCH && !a_empty;
  stitch #(.SampleWidth(SampleWidth)) u_stitch (
    .clk_i, .rst_ni(rst_ni && !flush_q),
    .in_valid_i(st_in_valid), .in_ready_o(st_in_ready), .in_data_i(lane16(a_word, a_tag[1:0])),
    .in_last_i(a_tag[7]), .in_count_i(a_tag[6:2]),
    .out_valid_o(st_out_valid), .out_ready_i(st_out_ready), .out_data_o(st_out), .out_count_o(st_out_count)
  );

  // Stitch: the member list (stream B, 32-bit entries: two per 64-bit beat, or two 16-bit beats
  // each) feeds the member reads (stream A); each member's sample index waits in `members` until
  // its group's average is out.
  logic        half_q;           // 64-bit beats: which entry of the word is next; 16-bit: the head is an entry's high beat
  logic [31:0] entry;
  logic        entry_valid;
  logic [IdxBits-1:0] mem_head;
  logic        mem_full, mem_empty, mem_pop;
  assign entry = Narrow ? {b_head[15:0], asm_q[47:32]} : (half_q ? b_word[63:32] : b_word[31:0]);
  // The entry's fields (MEMBER, docs/registers.md).
  localparam int unsigned SizeAt = gv_reg_pkg::MEMBER_SIZE_LSB, SizeW = gv_reg_pkg::MEMBER_SIZE_W;
  logic [IdxBits-1:0] entry_index;
  logic [SizeW-1:0]   entry_size;
  logic               entry_last;
  assign entry_index = entry[gv_reg_pkg::MEMBER_INDEX_LSB +: IdxBits];
  assign entry_size  = entry[SizeAt +: SizeW];
  assign entry_last  = entry[gv_reg_pkg::MEMBER_LAST_LSB];
  logic unused_bits;  // reserved entry bits, area bits beyond a sample index
  assign unused_bits = ^{entry[gv_reg_pkg::MEMBER_LAST_LSB-1:SizeAt+SizeW], area_all[2*gv_reg_pkg::GRID_M_W-1:IdxBits],
                         cfg.grid.m[gv_reg_pkg::GRID_M_W-1:LenBits], cfg.stitch_count[31:IdxBits]};
  fifo_sync #(.Width(IdxBits), .Depth(32), .Ram(1'b1)) u_members (
    .clk_i, .rst_ni, .clr_i(flush_q),
    .push_i(step_q == S_STITCH && a_fire), .data_i(entry_index),
    .pop_i(mem_pop), .data_o(mem_head), .empty_o(mem_empty), .full_o(mem_full), .count_o(unused_mem_count)
  );

  // ------------------------------------------------------------------------------------------
  // Read generators. Each walks the elements of its step and issues their beats: a_nb + 1 beats
  // of a 16-bit port for a wider element, one beat (one lane of it) of a 64-bit port.
  logic [IdxBits-1:0] ga_i_q;                // sample, word or entry index
  logic [2:0]         ga_j_q;                // sample-major passes: source word j, 7 = weights
  logic [1:0]         ga_s_q;                // Narrow: the beat of the element
  logic               ga_done_q;
  logic [WalkBits-1:0] ga_walk_q;           // idwt line walk of the reads
  logic [IdxBits-1:0]  ga_pos;
  assign ga_pos = ga_walk_q[PosAt +: IdxBits];
  logic [IdxBits:0]   gb_w_q;                // stream B's beats
  logic               gb_done_q;

  // Stream A's element size, in beats - 1: 64-bit table words 3, 48-bit weight words 2 (WEIGHT48,
  // a beat from each of its three planes), 32-bit coefficients 1, samples 0 (Narrow only; a
  // 64-bit beat holds any element).
  logic [1:0] a_nb;
  logic       a_elem_end;  // the request is its element's last beat
  always_comb begin
    a_nb = 2'd0;
    if (Narrow) begin
      if (is_load) a_nb = 2'd3;
      else if (is_map && ga_j_q == 3'd7) a_nb = 2'd2;
      else if (step_q == S_IDWT) a_nb = 2'd1;
    end
  end
  assign a_elem_end = ga_s_q == a_nb;

  // Stream A's base: at init the step's buffer (for idwt and stitch, the channel's plane); in a
  // sample-major pass, after each element, the plane of the next word (source planes j = 0..5,
  // 7 the weights).
  // A blend of ONE_CHAN reads two source words, j = CHAN of source 0 and 3 + CHAN of source 1,
  // each the channel's plane itself (BLEND_SRC0 and BLEND_SRC1).
  logic [2:0] ga_j_next, j_first, j_src1, j_lastsrc;
  logic       map_last_word;  // the sample's last word: its weights, or its last source if none
  waddr_t     a_base_q, a_bx, a_by;
  // A blend's first word, source 1's and its last source word, registered (a function of the
  // configuration); the step only selects them.
  logic [2:0] bl_first_q, bl_src1_q, bl_last_q;
  always_ff @(posedge clk_i) begin
    bl_first_q <= one_chan ? 3'(cfg.ops.chan) : 3'd0;
    bl_src1_q  <= one_chan ? 3'd3 + 3'(cfg.ops.chan) : 3'd3;
    bl_last_q  <= one_chan ? 3'd3 + 3'(cfg.ops.chan) : 3'd5;
  end
  assign j_first   = is_blend ? bl_first_q : 3'd0;
  assign j_src1    = bl_src1_q;
  assign j_lastsrc = is_blend ? bl_last_q : 3'd2;
  always_comb begin
    map_last_word = ga_j_q == 3'd7 || (skip_w && ga_j_q == j_lastsrc);
    if (map_last_word) ga_j_next = PerSample || ga_i_q[1:0] == 2'd3 ? j_first : 3'd7;
    else if (ga_j_q == j_lastsrc) ga_j_next = 3'd7;
    else ga_j_next = one_chan && is_blend ? j_src1 : ga_j_q + 1'b1;
    a_bx = a_base_q;
    a_by = '0;
    if (init_q) begin
      a_bx = ws_a;
      if (step_q == S_IDWT) a_by = coff_q;
      else if (step_q == S_STITCH) a_by = poff_q;
    end else if (Narrow && ga_j_q == 3'd7 && !a_elem_end) begin  // WEIGHT48's next plane
      a_by = plane;
    end else begin  // a sample-major pass's request
      if (ga_j_next == 3'd7) a_bx = ws_w;
      else if (ga_j_next == j_first) a_bx = ws_a;
      else if (is_blend && ga_j_next == j_src1) a_bx = ws_b;
      else a_by = plane;
    end
  end
  always_ff @(posedge clk_i) begin
    if (init_q || (is_map && a_fire && (a_elem_end || ga_j_q == 3'd7))) a_base_q <= a_bx + a_by;
  end

  // The beat of element n of 2^esz bytes in the base's buffer, and its sub-beat s (Narrow).
  function automatic waddr_t beat_of(input logic [IdxBits-1:0] n, input logic [1:0] esz, input logic [1:0] s);
    beat_of = Narrow ? (WordBits'(n) << (esz - 2'd1)) + WordBits'(s) : WordBits'(n) >> (2'd3 - esz);
  endfunction

  always_comb begin
    waddr_t off;  // the beat in the base's buffer
    a_req_valid = 1'b0;
    a_req_tag   = '0;
    off         = beat_of(ga_i_q, 2'd3, ga_s_q);
    entry_valid = step_q == S_STITCH && !b_empty && !ga_done_q && !hold && (!Narrow || half_q);
    if (!hold && !ga_done_q) begin
      if (is_load) begin
        a_req_valid = 1'b1;
      end else if (is_map) begin
        a_req_valid = 1'b1;
        if (ga_j_q == 3'd7) begin
          a_req_tag = 8'd7;
          if (Narrow) off = beat_of(ga_i_q, 2'd1, 2'd0);  // WEIGHT48: the sample's beat of the plane
        end else begin
          off       = beat_of(ga_i_q, 2'd1, 2'd0);
          a_req_tag = {3'd0, Narrow ? 2'd0 : ga_i_q[1:0], ga_j_q};  // the sample's lane, the source word
        end
      end else if (step_q == S_IDWT) begin
        a_req_valid = 1'b1;
        if (Narrow) begin  // each coefficient, low beat then high
          off = beat_of(final_pass ? ga_i_q : ga_pos, 2'd2, ga_s_q);
        end else if (final_pass) begin  // whole words of the plane, in raster order
          off       = WordBits'(ga_i_q);
          a_req_tag = {6'd0, {ga_i_q, 1'b1} < {1'b0, area}, 1'b0};
        end else begin
          off       = beat_of(ga_pos, 2'd2, 2'd0);
          a_req_tag = {7'd0, ga_pos[0]};
        end
      end else if (step_q == S_STITCH) begin
        a_req_valid = entry_valid && !mem_full;
        off         = beat_of(entry_index, 2'd1, 2'd0);
        a_req_tag   = {entry_last, entry_size, Narrow ? 2'd0 : entry_index[1:0]};
      end
      // Narrow: the beat within its element, and whether more follow (a_more at the head).
      if (Narrow && step_q != S_STITCH) a_req_tag[5:3] = {!a_elem_end, ga_s_q};
    end
    a_req_addr = a_base_q + off;
  end

  // Stream B: the prediction (the last idwt pass) or the member list, beat by beat.
  waddr_t b_bx, b_by;
  always_comb begin
    b_bx = b_req_addr;
    b_by = WordBits'(1);
    if (init_q) begin
      b_bx = ws_b;
      b_by = step_q == S_IDWT ? poff_q : '0;
    end
  end
  always_ff @(posedge clk_i) begin
    if (init_q || b_fire) b_req_addr <= b_bx + b_by;
  end
  always_comb begin
    b_req_valid = 1'b0;
    if (!hold && !gb_done_q) begin
      if (step_q == S_IDWT && final_pass && recon_pred) b_req_valid = 1'b1;
      else if (step_q == S_STITCH) b_req_valid = 1'b1;
    end
  end
  // Stream B's last beat: of m^2 samples (four to a 64-bit beat) or of the entries (two to a
  // 64-bit beat, two beats each on a 16-bit port).
  logic               gb_last;
  logic [IdxBits-1:0] last_entry;  // registered: STITCH.COUNT is written before START
  always_ff @(posedge clk_i) last_entry <= stitch_count - 1'b1;
  always_comb begin
    if (step_q == S_IDWT)
      gb_last = Narrow ? gb_w_q == (IdxBits+1)'(last_sample) : {gb_w_q, 2'b11} >= (IdxBits+3)'(last_sample);
    else
      gb_last = Narrow ? gb_w_q == {last_entry, 1'b1} : {gb_w_q, 1'b1} >= (IdxBits+2)'(last_entry);
  end

  // Stitch list checks: a group closes with `last` and its member count, 2..16.
  logic [4:0]         grp_q;  // members of the open group issued so far
  logic [IdxBits-1:0] se_q;   // entries issued
  // The check is registered (list_bad_q): the frame aborts a clock after the bad entry's read
  // was issued. That read returns a sample (addresses wrap within the memory) but nothing is
  // written from it: a group's average takes longer than a clock, and S_ABORT writes nothing.
  logic               list_bad, list_bad_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) list_bad_q <= 1'b0;
    else list_bad_q <= list_bad;
  end
  always_comb begin
    list_bad = 1'b0;
    if (step_q == S_STITCH && a_fire) begin
      if (entry_last) list_bad = entry_size != grp_q + 5'd1 || entry_size < 5'd2;
      else list_bad = grp_q == 5'd15 || se_q == last_entry;
      if (entry[gv_reg_pkg::MEMBER_INDEX_LSB +: gv_reg_pkg::MEMBER_INDEX_W] >= gv_reg_pkg::MEMBER_INDEX_W'(area))
        list_bad = 1'b1;  // a member outside the plane
    end
  end

  // ------------------------------------------------------------------------------------------
  // Consumers of stream A and B, and the write stream.
  logic               pred_ok;         // the last idwt pass has its prediction sample
  logic [1:0]         pl_q;            // lane of the prediction word
  logic [IdxBits-1:0] ca_i_q;          // records / table words / coefficients consumed
  logic [IdxBits-1:0] wi_q;            // output sample index
  logic [1:0]         wc_q;            // output channel of the sample-major passes
  logic [WalkBits-1:0] ww_walk_q;           // the same walk for the writes back
  logic [IdxBits-1:0]  ww_pos;
  assign ww_pos = ww_walk_q[PosAt +: IdxBits];
  logic [IdxBits-1:0] ws_q;            // stitch writes
  logic [4:0]         wb_k_q;          // member of the group being written
  logic               w_done_q;
  logic               w_valid, w_ready, w_fire, w_last;
  waddr_t             w_off;           // the beat in the base's buffer
  waddr_t             w_addr;
  logic [BeatBits-1:0]   w_data;
  logic [BeatBits/8-1:0] w_strb;
  logic               ww_s_q;          // Narrow: a coefficient's high beat is next
  logic               wr_valid_q;

  assign w_ready = !wr_valid_q || wr_ready_i;
  assign pred_ok = !recon_pred || !b_empty;

  // The reconstruction of the last pass: sat(prediction + residual) to B bits (§12.2).
  logic                   rc_valid;
  logic signed [CoefWidth-1:0] rc_res;
  logic signed [CoefWidth+1:0] rc_v;    // prediction + residual, before saturation
  assign rc_valid = step_q == S_IDWT && final_pass && !hold && (bypass ? !a_empty && !a_more : eng_out_valid);
  assign rc_res   = bypass ? cw_coef : eng_out;
  assign rc_v     = (CoefWidth+2)'(rc_res) + (recon_pred ? (CoefWidth+2)'($signed(lane16(b_word, pl_q))) : '0);
  // The saturation of rc_v to B bits happens after the write register (rc_sat, below): the sum
  // is registered whole, and the overflow test and the bound run between that register and the
  // port, off the adder's path. v lies in [-2^(B-1), 2^(B-1) - 1] when its bits from B - 1 up all
  // equal its sign: sat_mask marks those bits (a function of the configuration, B, registered
  // as bypass is); the bounds are its low bits, -2^(B-1) = sat_mask[15:0] and 2^(B-1) - 1 =
  // ~sat_mask[15:0] (B <= 16). START checked 8 <= B <= 16, so only bits 7..14 depend on B.
  logic [CoefWidth+1:0] sat_mask;
  logic [14:7]          sat_mid_q;
  logic [15:0] sat_full;
  assign sat_full = 16'hFFFF << (bit_depth - 5'd1);
  always_ff @(posedge clk_i) sat_mid_q <= sat_full[14:7];
  logic unused_sat;
  assign unused_sat = ^{sat_full[15], sat_full[6:0]};
  assign sat_mask = {{(CoefWidth-13){1'b1}}, sat_mid_q, 7'd0};
  function automatic logic [SampleWidth-1:0] rc_sat(input logic signed [CoefWidth+1:0] v,
                                                    input logic [CoefWidth+1:0] mask);
    logic over;
    over   = ((v ^ {(CoefWidth+2){v[CoefWidth+1]}}) & mask) != '0;
    rc_sat = !over ? v[SampleWidth-1:0] : (v[CoefWidth+1] ? mask[SampleWidth-1:0] : ~mask[SampleWidth-1:0]);
  endfunction

  // The write stream's base: at init the step's buffer (the channel's plane for idwt and
  // stitch); in a sample-major pass, after each write, the plane of the next channel.
  waddr_t w_base_q, w_bx, w_by;
  always_comb begin
    w_bx = w_base_q;
    w_by = plane;
    if (init_q) begin
      w_bx = ws_d;
      if (is_map) w_by = '0;
      else if (step_q == S_IDWT && !final_pass) w_by = coff_q;
      else w_by = poff_q;
    end else if (wc_q == ch_last_q) begin
      w_bx = ws_d;
      w_by = '0;
    end
  end
  always_ff @(posedge clk_i) begin
    if (init_q || (is_map && w_fire)) w_base_q <= w_bx + w_by;
  end

  // The strobes of a sample's lane, of a coefficient's half (64-bit beats; a 16-bit beat is whole).
  function automatic logic [BeatBits/8-1:0] strb16(input logic [1:0] lane);
    strb16 = Narrow ? '1 : (BeatBits/8)'(8'b11 << {lane, 1'b0});
  endfunction
  function automatic logic [BeatBits/8-1:0] strb32(input logic half);
    strb32 = Narrow ? '1 : (BeatBits/8)'(half ? 8'hF0 : 8'h0F);
  endfunction
  function automatic logic [BeatBits-1:0] rep16(input logic [15:0] v);
    rep16 = {Lanes16{v}};
  endfunction

  logic [31:0] eng32;  // a coefficient as its int32 (docs/registers.md)
  assign eng32 = 32'(eng_out);
  always_comb begin
    w_valid       = 1'b0;
    w_off         = beat_of(wi_q, 2'd1, 2'd0);
    w_data        = '0;
    w_strb        = '0;
    w_last        = 1'b0;
    aff_out_ready = 1'b0;
    bl_out_ready  = 1'b0;
    eng_out_ready = 1'b0;
    st_out_ready  = 1'b0;
    mem_pop       = 1'b0;
    if (step_q == S_AFF0 || step_q == S_AFF1 || step_q == S_BLEND) begin
      w_valid = is_blend ? bl_out_valid : aff_out_valid;
      w_data  = rep16(is_blend ? bl_out : aff_out);
      w_strb  = strb16(wi_q[1:0]);
      w_last  = wi_q == last_sample && wc_q == ch_last_q;
      aff_out_ready = !is_blend && w_ready;
      bl_out_ready  = is_blend && w_ready;
    end else if (step_q == S_IDWT && !final_pass) begin
      w_valid = eng_out_valid;
      w_off   = beat_of(ww_pos, 2'd2, {1'b0, ww_s_q});
      w_data  = Narrow ? rep16(ww_s_q ? eng32[31:16] : eng32[15:0]) : BeatBits'({2{eng32}});
      w_strb  = strb32(ww_pos[0]);
      w_last  = ww_walk_q[2*LenBits-1:0] == {2{g - 1'b1}} && (!Narrow || ww_s_q);
      eng_out_ready = w_ready && (!Narrow || ww_s_q);  // a 16-bit port writes the low beat, then the high
    end else if (step_q == S_IDWT) begin
      w_valid = rc_valid && pred_ok;
      w_data  = rep16(rc_v[SampleWidth-1:0]);  // the rest of rc_v in wr_vhi_q, saturated after
      w_strb  = strb16(wi_q[1:0]);
      w_last  = wi_q == last_sample;
      eng_out_ready = !bypass && w_ready && pred_ok;
    end else if (step_q == S_STITCH) begin
      w_valid = st_out_valid && !mem_empty;
      w_off   = beat_of(mem_head, 2'd1, 2'd0);
      w_data  = rep16(st_out);
      w_strb  = strb16(mem_head[1:0]);
      w_last  = ws_q == last_entry;
      st_out_ready = w_ready && !mem_empty && wb_k_q == st_out_count - 5'd1;
      mem_pop = w_ready && w_valid;
    end
    if (w_done_q) w_valid = 1'b0;
    w_addr = w_base_q + w_off;
  end
  assign w_fire = w_valid && w_ready;

  // Stream A pops, per step.
  assign rec_free = !rec_valid_q || (map_fire && beat_q == ch_last_q);
  assign rec_last = (a_tag[2:0] == 3'd7 && !a_more) || (skip_w && a_tag[2:0] == j_lastsrc);  // completes a record
  assign smp_pop  = is_map && a_pop && a_tag[2:0] != 3'd7;
  assign rec_take = is_map && a_pop && rec_last;
  // A lower beat of an element is popped into asm_q as soon as it is at the head; the element
  // is used when its last beat is.
  always_comb begin
    a_pop         = 1'b0;
    coef_we_aff   = 1'b0;
    coef_we_blend = 1'b0;
    if (!a_empty && !hold) begin
      if (a_more) begin
        a_pop = 1'b1;
      end else if (is_load) begin
        a_pop         = 1'b1;
        coef_we_aff   = step_q != S_LOADB;
        coef_we_blend = step_q == S_LOADB && a_pop;
      end else if (is_map) begin
        a_pop = !rec_last || rec_free;
      end else if (step_q == S_IDWT) begin
        a_pop = cw_last && (bypass ? w_fire : eng_in_valid && eng_in_ready);
      end else if (step_q == S_STITCH) begin
        a_pop = st_in_ready;
      end
    end
  end
  // Stream B pops: the prediction beat after its last sample (the fourth of a 64-bit beat, or the
  // plane's last), the list beat after its last entry (the second of a 64-bit beat, or the
  // list's last); on a 16-bit port an entry's low beat goes to asm_q first.
  logic b_low;  // Narrow, stitch: the head is an entry's low beat
  assign b_low = Narrow && step_q == S_STITCH && !half_q && !b_empty && !hold;
  always_comb begin
    b_pop = 1'b0;
    if (step_q == S_IDWT && final_pass && recon_pred)
      b_pop = w_fire && (Narrow || pl_q == 2'd3 || wi_q == last_sample);
    else if (step_q == S_STITCH)
      b_pop = b_low || (a_fire && (Narrow || half_q || se_q == last_entry));
  end
  assign asm_in = (a_pop && a_more) || b_low;

  // ------------------------------------------------------------------------------------------
  // Sequencing.
  logic step_done;
  assign step_done = !hold && (is_load ? ca_i_q == tw_q : w_done_q && !wr_valid_q);

  // The step after s (S_IDLE: the first after AFF0's), skipping disabled ones; PRED_ONLY ends
  // the frame after the prediction (START refused it without a prediction pass).
  step_e recon;
  assign recon = pred_only ? S_IDLE : S_IDWT;
  function automatic step_e after(input step_e s, input logic a1, input logic b, input logic s_en);
    unique case (s)
      S_LOAD0:            after = S_AFF0;
      S_IDLE, S_AFF0:  after = a1 ? S_LOAD1 : (b ? S_LOADB : recon);
      S_LOAD1:            after = S_AFF1;
      S_AFF1:             after = b ? S_LOADB : recon;
      S_LOADB:            after = S_BLEND;
      S_BLEND:            after = recon;
      S_IDWT:             after = s_en ? S_STITCH : S_IDLE;
      default:               after = S_IDLE;  // S_STITCH, S_ABORT
    endcase
  endfunction

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      step_q       <= S_IDLE;
      done_q       <= 1'b0;
      err_q        <= '0;
      init_q       <= 1'b0;
      fetch_q      <= 1'b0;
      fk_q         <= '0;
      flush_q      <= 1'b0;
    end else begin
      logic go;  // a step or pass begins: its buffers are fetched (BufRam), then init_q
      go      = 1'b0;
      flush_q <= 1'b0;
      init_q  <= 1'b0;
      if (fetch_q) begin
        fk_q <= fk_q + 1'b1;
        if (fk_q == 3'd4) begin
          fetch_q <= 1'b0;
          init_q  <= 1'b1;
        end
      end
      if (start_q) begin
        err_q  <= check_q;
        done_q <= 1'b0;
        if (check_q == '0) begin
          step_q       <= aff0_en ? S_LOAD0 : after(S_IDLE, aff1_en, blend_en, stitch_count != '0);
          go           = 1'b1;
        end
      end else if (list_bad_q) begin
        err_q[gv_reg_pkg::E_STITCH] <= 1'b1;
        step_q <= S_ABORT;
      end else if (step_q == S_ABORT) begin
        // Wait for the outstanding reads and the write in flight, then clear the datapath.
        if (a_inflight_q == '0 && b_inflight_q == '0 && !wr_valid_q && !flush_q) begin
          flush_q <= 1'b1;
          step_q  <= S_IDLE;
          done_q  <= 1'b1;
        end
      end else if (busy && step_done) begin
        go = 1'b1;
        if (adv_step) begin
          step_q <= after(step_q, aff1_en, blend_en, stitch_count != '0);
          if (after(step_q, aff1_en, blend_en, stitch_count != '0) == S_IDLE) begin
            done_q <= 1'b1;
            go     = 1'b0;
          end
        end
      end
      if (busy_write) err_q[gv_reg_pkg::E_BUSY] <= 1'b1;  // refused: the frame's configuration is in use
      if (go) begin
        if (BufRam) begin
          fetch_q <= 1'b1;
          fk_q    <= '0;
        end else begin
          init_q <= 1'b1;
        end
      end
    end
  end
  assign hold = init_q || fetch_q;

  // The pass, channel and level of a step: cleared when a frame starts (run) or a step ends
  // (adv_step), advanced when a pass ends (adv_pass: the next idwt pass) or a channel's passes
  // do (adv_chan). Kept out of the reset block above, so that the clears are the flip-flops' own
  // synchronous reset and the advances their enable.
  logic run, adv, adv_pass, adv_chan, adv_step, pass_clr;
  assign run      = start_q && check_q == '0;
  assign pass_clr = !rst_ni || run || adv_step;
  assign adv      = !start_q && !list_bad_q && step_q != S_ABORT && busy && step_done;
  assign adv_pass = adv && step_q == S_IDWT && !final_pass;
  assign adv_chan = adv && !adv_pass && (step_q == S_IDWT || step_q == S_STITCH) && !one_chan && chan_q != 2'd2;
  assign adv_step = adv && !adv_pass && !adv_chan;
  always_ff @(posedge clk_i) begin
    if (pass_clr) begin
      chan_q <= '0;
      poff_q <= '0;
      coff_q <= '0;
    end else if (adv_chan) begin
      chan_q <= chan_q + 1'b1;
      poff_q <= poff_q + plane;
      coff_q <= coff_q + cplane;
    end
    if (run || adv_chan) begin
      lv_q  <= levels;
      row_q <= 1'b0;
      fp_q  <= 1'b0;
    end else if (adv_pass) begin
      if (row_q) lv_q <= lv_q - 1'b1;
      row_q <= !row_q;
      fp_q  <= !row_q && lv_q == 4'd1;
    end
  end

  // The cycle counters (CYCLES, CYC_*): cleared by reset and by a START that runs, advanced
  // while busy. The reset is taken synchronously so that both clears map onto the flip-flops'
  // own synchronous reset (SB_DFFESR) instead of a gate per bit.
  logic cyc_clr;
  assign cyc_clr = !rst_ni || run;
  always_ff @(posedge clk_i) begin
    if (cyc_clr) begin
      cyc_q        <= '0;
      cyc_pred_q   <= '0;
      cyc_idwt_q   <= '0;
      cyc_stitch_q <= '0;
    end else if (busy) begin
      cyc_q <= cyc_q + 1'b1;
      if (step_q == S_IDWT) cyc_idwt_q <= cyc_idwt_q + 1'b1;
      else if (step_q == S_STITCH) cyc_stitch_q <= cyc_stitch_q + 1'b1;
      else if (step_q != S_ABORT) cyc_pred_q <= cyc_pred_q + 1'b1;
    end
  end

  // Counters of the step: cleared on init (every step starts with it, so they need no reset),
  // advanced by the read, consume and write fires.
  always_ff @(posedge clk_i) begin
    if (init_q || flush_q) begin
      ga_i_q <= '0; ga_j_q <= j_first; ga_s_q <= '0; ga_done_q <= 1'b0;
      ga_walk_q <= '0;
      gb_w_q <= '0; gb_done_q <= 1'b0;
      ca_i_q <= '0; ld_patch_q <= '0; ld_chan_q <= ch_first_q; ld_sel_q <= '0;
      rec_valid_q <= 1'b0; beat_q <= ch_first_q; pair_lane_q <= 1'b0; pl_q <= '0;
      half_q <= 1'b0; grp_q <= '0; se_q <= '0;
      wi_q <= '0; wc_q <= ch_first_q; ww_walk_q <= '0; ww_s_q <= 1'b0;
      ws_q <= '0; wb_k_q <= '0; w_done_q <= 1'b0;
    end else begin
      // Stream A requests: the element's beats, then the element.
      if (a_fire && !a_elem_end) ga_s_q <= ga_s_q + 1'b1;
      if (a_fire && a_elem_end) begin
        ga_s_q <= '0;
        if (is_load) begin
          ga_i_q <= ga_i_q + 1'b1;
          if (ga_i_q == tw_last_q) ga_done_q <= 1'b1;
        end else if (is_map) begin
          ga_j_q <= ga_j_next;
          if (map_last_word) begin
            ga_i_q <= ga_i_q + 1'b1;
            if (ga_i_q == last_sample) ga_done_q <= 1'b1;
          end
        end else if (step_q == S_IDWT && final_pass) begin
          ga_i_q <= ga_i_q + 1'b1;
          if (Narrow ? ga_i_q == last_sample : {ga_i_q, 1'b1} >= (IdxBits+1)'(last_sample)) ga_done_q <= 1'b1;
        end else if (step_q == S_IDWT) begin
          ga_walk_q <= walk_next(ga_walk_q, g, line_step, elem_step);
          if (ga_walk_q[2*LenBits-1:0] == {2{g - 1'b1}}) ga_done_q <= 1'b1;
        end else if (step_q == S_STITCH) begin
          se_q   <= se_q + 1'b1;
          if (!Narrow) half_q <= !half_q;
          grp_q  <= entry_last ? 5'd0 : grp_q + 5'd1;
          if (se_q == last_entry) ga_done_q <= 1'b1;
        end
      end
      // Stream B requests.
      if (b_fire) begin
        gb_w_q <= gb_w_q + 1'b1;
        if (gb_last) gb_done_q <= 1'b1;
      end
      if (Narrow && step_q == S_STITCH && b_pop) half_q <= !half_q;  // the entry's other beat
      // Stream A consumption.
      if (a_pop && is_load && !a_more) begin
        ca_i_q <= ca_i_q + 1'b1;
        if (ld_sel_q == (step_q == S_LOADB ? 2'd2 : 2'd3)) begin
          ld_sel_q <= '0;
          if (ld_chan_q == ch_last_q) begin
            ld_chan_q  <= ch_first_q;
            ld_patch_q <= ld_patch_q + 1'b1;
          end else begin
            ld_chan_q <= ld_chan_q + 1'b1;
          end
        end else begin
          ld_sel_q <= ld_sel_q + 1'b1;
        end
      end
      if (is_map) begin
        if (rec_take) begin
          rec_valid_q <= 1'b1;
          rec_w_q <= w_word;
          ca_i_q  <= ca_i_q + 1'b1;
        end else if (map_fire && beat_q == ch_last_q) begin
          rec_valid_q <= 1'b0;
        end
        if (map_fire) beat_q <= beat_q == ch_last_q ? ch_first_q : beat_q + 1'b1;
      end
      if (step_q == S_IDWT && final_pass && a_tag[1] &&
          (bypass ? w_fire : eng_in_valid && eng_in_ready))
        pair_lane_q <= !pair_lane_q;
      // Writes.
      if (w_fire) begin
        if (w_last) w_done_q <= 1'b1;
        if (is_map) begin
          if (wc_q == ch_last_q) begin
            wc_q <= ch_first_q;
            wi_q <= wi_q + 1'b1;
          end else begin
            wc_q <= wc_q + 1'b1;
          end
        end else if (step_q == S_IDWT && final_pass) begin
          wi_q <= wi_q + 1'b1;
          pl_q <= pl_q + 1'b1;
        end else if (step_q == S_IDWT) begin
          if (Narrow) ww_s_q <= !ww_s_q;
          if (!Narrow || ww_s_q) ww_walk_q <= walk_next(ww_walk_q, g, line_step, elem_step);
        end else if (step_q == S_STITCH) begin
          ws_q   <= ws_q + 1'b1;
          wb_k_q <= wb_k_q == st_out_count - 5'd1 ? 5'd0 : wb_k_q + 5'd1;
        end
      end
    end
  end

  // The write register: decouples the kernels from the port. A reconstructed sample is held as
  // its unsaturated sum (the low bits in wr_data_q, the rest in wr_vhi_q) and saturated on the
  // way out (rc_sat: the configuration's mask, constant while the core runs).
  logic [BeatBits-1:0]           wr_data_q;
  logic [CoefWidth+1:SampleWidth] wr_vhi_q;
  logic                          wr_rc_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      wr_valid_q <= 1'b0;
      wr_addr_o  <= '0;
      wr_data_q  <= '0;
      wr_vhi_q   <= '0;
      wr_rc_q    <= 1'b0;
      wr_strb_o  <= '0;
    end else if (w_ready) begin
      wr_valid_q <= w_fire;
      if (w_fire) begin
        wr_addr_o <= {w_addr, ByteBits'(0)};
        wr_data_q <= w_data;
        wr_vhi_q  <= rc_v[CoefWidth+1:SampleWidth];
        wr_rc_q   <= step_q == S_IDWT && final_pass;
        wr_strb_o <= w_strb;
      end
    end
  end
  assign wr_valid_o = wr_valid_q;
  assign wr_data_o  = wr_rc_q ? rep16(rc_sat({wr_vhi_q, wr_data_q[SampleWidth-1:0]}, sat_mask)) : wr_data_q;

  // ------------------------------------------------------------------------------------------
  // Assertions (gv_assert.svh), checked in every co-simulation.
  // Memory ports: a request or a write is held, unchanged, until the port takes it.
  `GV_HANDSHAKE(ReadReq, rd_req_valid_o, rd_req_ready_i, rd_req_addr_o)
  `GV_HANDSHAKE(Write, wr_valid_o, wr_ready_i, {wr_addr_o, wr_data_o, wr_strb_o})
  // A response always has a stream to go to: never more outstanding than the queues hold.
  `GV_ASSERT(ResponseExpected, !rd_rsp_valid_i || !pend_empty)
  `GV_ASSERT(CreditsA, a_inflight_q + CntBits'(a_count) <= CntBits'(RspDepth))
  `GV_ASSERT(CreditsB, b_inflight_q + CntBits'(b_count) <= CntBits'(RspDepth))
  // A step is one of the enumerated ones.
  `GV_ASSERT(StepKnown, step_q <= S_ABORT)
  // fp_q is the last pass's flag: the row pass of level 1.
  `GV_ASSERT(FinalPassTracked, !busy || step_q != S_IDWT || fp_q == (lv_q == 4'd1 && row_q))

endmodule
