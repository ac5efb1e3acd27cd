// The decoder core's register file and validation (docs/registers.md; names, offsets, fields and
// the cfg_t view from gv_reg_pkg, generated from rtl/gv_core_regs.json): the configuration
// registers, written only while the core is idle; the read mux over them and over the status the
// sequencer reports; and, combinationally, the check START applies, one ERROR bit per rule.
`include "gv_assert.svh"

module gv_core_regs #(
  parameter int unsigned MaxGrid = gv_reg_pkg::MaxGridDefault,
  parameter int unsigned PatchBits = gv_reg_pkg::PatchBitsDefault,
  parameter int unsigned AddrBits = 32,   // the memory is 2^AddrBits bytes
  parameter bit          Serial = 1'b0,   // reported in CAPS
  parameter int unsigned BeatBits = 64,   // reported in CAPS
  parameter bit          ChanOnly = 1'b0, // every START does one channel (CAPS.CHAN_ONLY)
  parameter bit          CfgReadable = 1'b1,  // 0: the configuration registers read as 0 (no read mux), and
                                              // the buffer address registers live in a memory (buf_*)
  localparam int unsigned NumErrors = gv_reg_pkg::NumErrors,
  localparam int unsigned LenBits = gv_reg_pkg::GRID_M_W
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  // The register port: writes at the clock edge, reads combinational.
  input  logic                 reg_we_i,
  input  logic [7:0]           reg_addr_i,
  input  logic [31:0]          reg_wdata_i,
  output logic [31:0]          reg_rdata_o,
  // From the sequencer.
  input  logic                 busy_i,
  input  logic                 done_i,
  input  logic [NumErrors-1:0] err_i,
  input  gv_reg_pkg::step_e    step_i,
  input  logic [31:0]          cyc_i,
  input  logic [31:0]          cyc_pred_i,
  input  logic [31:0]          cyc_idwt_i,
  input  logic [31:0]          cyc_stitch_i,
  // To the sequencer.
  output gv_reg_pkg::cfg_t     cfg_o,         // the configuration registers, by name and field
  output logic [2*LenBits-1:0] area_o,        // M^2
  output logic [NumErrors-1:0] check_o,       // what START would find wrong
  output logic                 start_o,       // CTRL.START written
  output logic                 busy_write_o,  // a register written while busy (refused)
  // CfgReadable = 0: the buffer address registers (AFF0_SRC .. STITCH_LIST) are not in cfg_o
  // (they read there as 0) but in a memory: buf_sel_i (the register's index from AFF0_SRC)
  // gives its beat address (the byte address >> log2(BeatBits / 8)) on buf_addr_o at the next clock.
  input  logic [3:0]           buf_sel_i,
  output logic [AddrBits-$clog2(BeatBits/8)-1:0] buf_addr_o
);

  localparam int unsigned First = gv_reg_pkg::CFG_FIRST, Last = gv_reg_pkg::CFG_LAST;
  localparam int unsigned CfgBits = 32 * (Last - First + 1);
  // The bits an address register stores: AddrBits of them (the others read as 0; writing one
  // sets that register's `far` flag, which START reports as RANGE).
  localparam logic [31:0] AddrMask = AddrBits >= 32 ? 32'hFFFF_FFFF : (32'd1 << AddrBits) - 32'd1;

  // The configuration registers, word First at the bottom (a net: each word drives its bits).
  wire logic [CfgBits-1:0] cfg_q;
  assign cfg_o = cfg_q;  // the struct's layout is the words', word First lowest
  localparam int unsigned BufFirst = gv_reg_pkg::R_AFF0_SRC, BufLast = gv_reg_pkg::R_STITCH_LIST;
  localparam bit BufRam = !CfgReadable;

  logic [5:0] word;
  logic       reg_cfg;  // the port addresses a configuration register (bit 7: beyond the map)
  assign word         = reg_addr_i[7:2];
  assign reg_cfg      = reg_addr_i[7] == 1'b0 && gv_reg_pkg::CfgRegs[reg_addr_i[6:2]];
  assign start_o      = reg_we_i && word == 6'(gv_reg_pkg::R_CTRL) && reg_wdata_i[gv_reg_pkg::CTRL_START_LSB];
  assign busy_write_o = reg_we_i && busy_i;

  logic [5:0] slot;  // the configuration word addressed, from 0
  assign slot = word - 6'(First);

  // One enable per word (a decoder, not a shifter over all of cfg_q).
  logic [Last-First:0] far_q;    // an address register written with bits beyond AddrBits
  wire logic [Last-First:0] align_q;  // a buffer address register (in the memory) not 8-byte aligned
  logic [Last-First:0] wr_word;  // this clock writes word r
  for (genvar r = 0; r < Last - First + 1; r++) begin : g_word
    localparam logic [31:0] Keep = gv_reg_pkg::AddrRegs[First + r] ? AddrMask : 32'hFFFF_FFFF;
    localparam bit InRam = BufRam && First + r >= BufFirst && First + r <= BufLast;
    assign wr_word[r] = reg_we_i && !busy_i && reg_cfg && slot == 6'(r);
    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) far_q[r] <= 1'b0;
      else if (wr_word[r]) far_q[r] <= (reg_wdata_i & ~Keep) != '0;
    end
    if (InRam) begin : g_ram
      logic a;
      always_ff @(posedge clk_i or negedge rst_ni) begin
        if (!rst_ni) a <= 1'b0;
        else if (wr_word[r]) a <= reg_wdata_i[2:0] != 3'd0;
      end
      assign align_q[r]        = a;
      assign cfg_q[32*r +: 32] = '0;
    end else begin : g_reg
      logic [31:0] q;
      always_ff @(posedge clk_i or negedge rst_ni) begin
        if (!rst_ni) q <= '0;
        else if (wr_word[r]) q <= reg_wdata_i & Keep;
      end
      assign align_q[r]        = 1'b0;
      assign cfg_q[32*r +: 32] = q;
    end
  end

  // The buffer address registers' memory (CfgReadable = 0): written like the registers, read
  // synchronously (EBR), only while the core is busy, when nothing writes it.
  if (BufRam) begin : g_buf
    (* no_rw_check *) logic [AddrBits-$clog2(BeatBits/8)-1:0] buf_mem [BufLast - BufFirst + 1];
    always_ff @(posedge clk_i) begin
      if (wr_word[BufFirst - First +: BufLast - BufFirst + 1] != '0)
        buf_mem[4'(word - 6'(BufFirst))] <= reg_wdata_i[AddrBits-1:$clog2(BeatBits/8)];
      if (busy_i) buf_addr_o <= buf_mem[buf_sel_i];
    end
  end else begin : g_no_buf
    assign buf_addr_o = '0;
  end

  logic [31:0] cfg_word;  // the configuration word addressed, for reads
  always_comb begin
    cfg_word = '0;
    for (int r = 0; r < Last - First + 1; r++) if (slot == 6'(r)) cfg_word = cfg_q[32*r +: 32];
  end

  always_comb begin
    unique case (word)
      6'(gv_reg_pkg::R_STATUS): begin
        reg_rdata_o = '0;
        reg_rdata_o[gv_reg_pkg::STATUS_BUSY_LSB]  = busy_i;
        reg_rdata_o[gv_reg_pkg::STATUS_DONE_LSB]  = done_i;
        reg_rdata_o[gv_reg_pkg::STATUS_ERROR_LSB] = err_i != '0;
        reg_rdata_o[gv_reg_pkg::STATUS_STEP_LSB +: gv_reg_pkg::STATUS_STEP_W] = step_i;
      end
      6'(gv_reg_pkg::R_CYCLES):     reg_rdata_o = cyc_i;
      6'(gv_reg_pkg::R_CYC_PRED):   reg_rdata_o = cyc_pred_i;
      6'(gv_reg_pkg::R_CYC_IDWT):   reg_rdata_o = cyc_idwt_i;
      6'(gv_reg_pkg::R_CYC_STITCH): reg_rdata_o = cyc_stitch_i;
      6'(gv_reg_pkg::R_ERROR):      reg_rdata_o = 32'(err_i);
      6'(gv_reg_pkg::R_ID):         reg_rdata_o = gv_reg_pkg::CORE_ID;
      6'(gv_reg_pkg::R_CAPS): begin
        reg_rdata_o = '0;
        reg_rdata_o[gv_reg_pkg::CAPS_ADDR_BITS_LSB +: gv_reg_pkg::CAPS_ADDR_BITS_W]   = gv_reg_pkg::CAPS_ADDR_BITS_W'(AddrBits);
        reg_rdata_o[gv_reg_pkg::CAPS_PATCH_BITS_LSB +: gv_reg_pkg::CAPS_PATCH_BITS_W] = gv_reg_pkg::CAPS_PATCH_BITS_W'(PatchBits);
        reg_rdata_o[gv_reg_pkg::CAPS_SERIAL_LSB]                                      = Serial;
        reg_rdata_o[gv_reg_pkg::CAPS_CFG_READABLE_LSB]                                = CfgReadable;
        reg_rdata_o[gv_reg_pkg::CAPS_BEAT_LSB +: gv_reg_pkg::CAPS_BEAT_W]             = BeatBits == 16 ? 2'd0 : 2'd2;
        reg_rdata_o[gv_reg_pkg::CAPS_MAX_GRID_LSB +: gv_reg_pkg::CAPS_MAX_GRID_W]     = gv_reg_pkg::CAPS_MAX_GRID_W'(MaxGrid);
        reg_rdata_o[gv_reg_pkg::CAPS_CHAN_ONLY_LSB]                                  = ChanOnly;
      end
      default:                      reg_rdata_o = CfgReadable && reg_cfg ? cfg_word : 32'd0;
    endcase
  end

  // One ERROR bit per rule (docs/registers.md, "ERROR bits").
  gv_reg_pkg::cfg_t c;
  logic [LenBits-1:0] mm1, low;
  logic aff_en;
  assign c      = cfg_o;
  assign mm1    = c.grid.m - 1'b1;
  assign low    = (LenBits'(1) << c.grid.levels) - 1'b1;
  assign area_o = c.grid.m * c.grid.m;
  assign aff_en = c.ops.aff0 || c.ops.aff1;
  always_comb begin
    logic [31:0] addr_or;
    check_o = '0;
    if (c.grid.m < LenBits'(2) || c.grid.m > LenBits'(MaxGrid) || c.grid.rsvd_15_13 != '0 ||
        c.grid.levels > 4'(gv_reg_pkg::MaxLevels) ||
        (c.grid.levels != 4'd0 && ((mm1 & low) != '0 || (mm1 >> c.grid.levels) == '0)))
      check_o[gv_reg_pkg::E_GRID] = 1'b1;
    if (c.grid.filter == 2'd3 || c.grid.bit_depth < 5'd8 || c.grid.bit_depth > 5'd16 ||
        (c.ops.one_chan && c.ops.chan == 2'd3) || (ChanOnly && !c.ops.one_chan) || (c.ops.pred_only && !aff_en && !c.ops.blend))
      check_o[gv_reg_pkg::E_FORMAT] = 1'b1;
    if ((aff_en && (c.frac.affine < 5'd8 || c.frac.affine > 5'd24)) ||
        (c.ops.blend && (c.frac.blend < 5'd6 || c.frac.blend > 5'd16)))
      check_o[gv_reg_pkg::E_FRAC] = 1'b1;
    if ((c.ops.aff0 && (c.counts.aff0 == '0 || c.counts.aff0 > 9'((1 << PatchBits)))) ||
        (c.ops.aff1 && (c.counts.aff1 == '0 || c.counts.aff1 > 9'((1 << PatchBits)))) ||
        (c.ops.blend && (c.bcount.count == '0 || c.bcount.count > 9'((1 << PatchBits)))) ||
        c.stitch_count[31:gv_reg_pkg::StitchCountBits] != '0 || c.stitch_count > 32'(area_o))
      check_o[gv_reg_pkg::E_COUNT] = 1'b1;
    addr_or = '0;
    for (int r = First; r <= Last; r++) if (gv_reg_pkg::AddrRegs[r]) addr_or = addr_or | cfg_q[32*(r-First) +: 32];
    if (addr_or[2:0] != 3'd0 || align_q != '0) check_o[gv_reg_pkg::E_ALIGN] = 1'b1;
    if (c.plane < 32'(area_o) * 2 || c.cplane < 32'(area_o) * 4) check_o[gv_reg_pkg::E_STRIDE] = 1'b1;
    if (far_q != '0) check_o[gv_reg_pkg::E_RANGE] = 1'b1;
  end

  logic unused_bits;  // byte offsets within a register; the address registers are checked as words
  assign unused_bits = ^{reg_addr_i[1:0], c, buf_sel_i};

  // The configuration is what was written, and holds while a frame runs.
  `GV_ASSERT_NEXT(ConfigHeldWhileBusy, busy_i, cfg_q == $past(cfg_q))

endmodule
