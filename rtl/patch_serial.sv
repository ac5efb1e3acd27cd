// The low-area evaluation shared by kernels `affine` and `blend` (their parameter Serial = 1):
// the same patch-mixed linear form as the one-sample-per-clock pipes (docs/bitstream.md §10.2,
// §11), one term per clock through three 16x16 multipliers, with the coefficient table in
// one synchronously read memory (iCE40 EBR). Per weight entry k that is used (entry 0 always,
// and unless global every entry with a non-zero weight; an entry of weight 0 adds 0):
//   acc_k = bias_k + sum_t c_k,t * x_t                                     (Terms + 1 clocks)
//   y_k   = sat(acc_k >>> frac)
//   out   = (sum_k w_k * y_k + 128) >>> 8                                 (global: w_0 = 256)
// so a beat takes (terms + 1) clocks per entry used, back to back, with no bubble between beats.
// affine: terms 3, c = a_c0..a_c2, bias = b_c (gv::affine_bias: the centres, the translation
// and the rounding folded in); blend: terms 2, c = alpha, beta, bias = b_c (gv::blend_bias:
// gamma << (Fb - Fg) and the rounding).
// The number of terms is an input (at most the parameter Terms), so one engine can serve both
// kernels: the low-area core runs its affine and blend passes through a single instance.
//
// XMem = 0: a beat's samples x_t come with it (in_x_i) and are held for its terms. XMem = 1: the
// caller keeps them (the low-area core, in a memory of its sample records): as each term is
// issued (x_re_o) the engine names it (x_term_o: t - 1, or 0 for the bias, of the beat's channel
// x_chan_o), and x_i is the operand the clock after, read only when x_re_o is high.
//
// Table row {patch, channel, sel}: sel 0..terms-1 are the multiplicands, sel terms the bias.
// A multiplicand c is split as c = hi * 2^15 + lo, lo = c[14:0] (unsigned), hi = c >>> 15, so
// each product is two 16x16 signed products (one SB_MAC16 each):
//   c * x = ((hi * x) <<< 15) + lo * x,   exact when |c| < 2^30 (hi fits 16 bits signed);
// the syntax bounds |a| < 2^(F+4) <= 2^28 and |alpha|, |beta| < 2^(Fb+2) <= 2^18 (§6.2).
`include "gv_assert.svh"

module patch_serial #(
  parameter int unsigned SampleWidth = 16,  // B <= 16 (one multiplier operand)
  parameter int unsigned PatchBits = 4,
  parameter int unsigned WeightBits = 9,
  parameter int unsigned Terms = 3,         // the most products per entry, 1..3
  parameter int unsigned CoefWidth = 48,    // table row: the bias's width, >= 31
  parameter int unsigned AccWidth = 48,     // acc_k
  parameter bit          XMem = 1'b0        // the operands from the caller's memory (x_*), not in_x_i
) (
  input  logic                             clk_i,
  input  logic                             rst_ni,
  input  logic [4:0]                       frac_i,
  input  logic [4:0]                       bit_depth_i,   // B <= SampleWidth: y_k saturates to B bits
  input  logic [1:0]                       terms_i,       // products per entry, 1..Terms
  input  logic                             global_i,
  input  logic                             coef_we_i,
  input  logic [PatchBits-1:0]             coef_patch_i,
  input  logic [1:0]                       coef_chan_i,
  input  logic [1:0]                       coef_sel_i,
  input  logic signed [CoefWidth-1:0]      coef_data_i,
  input  logic                             in_valid_i,
  output logic                             in_ready_o,
  input  logic [1:0]                       in_chan_i,
  input  logic [Terms*SampleWidth-1:0]     in_x_i,        // XMem = 0: x_t at [t*SampleWidth +: SampleWidth]
  output logic                             x_re_o,        // XMem = 1: a term is issued
  output logic [1:0]                       x_term_o,      //   its operand: x_(x_term_o)
  output logic [1:0]                       x_chan_o,      //   of the beat's channel
  input  logic [SampleWidth-1:0]           x_i,           //   the clock after x_re_o
  input  logic [4*PatchBits-1:0]           in_patch_i,
  input  logic [4*WeightBits-1:0]          in_weight_i,
  output logic                             out_valid_o,
  input  logic                             out_ready_i,
  output logic signed [SampleWidth-1:0]    out_data_o
);

  localparam int unsigned Rows = 1 << (PatchBits + 4);
  localparam int unsigned TermBits = 2;                          // t = 0 (bias), 1..Terms
  localparam int unsigned LoBits = 15;                           // c = hi * 2^LoBits + lo
  localparam int unsigned ProdWidth = SampleWidth + 16;          // one 16x16 product
  localparam int unsigned WeightedWidth = SampleWidth + WeightBits + 1;
  localparam int unsigned SumWidth = WeightedWidth + 2;          // four weighted terms and 128

  // The coefficient table, one write and one read per clock. The caller loads it before the
  // beats that read it and never while they run (assertion TableWriteWhenIdle), so a read and a
  // write never meet: Yosys need not build the logic that would define their collision.
  (* no_rw_check *) logic [CoefWidth-1:0] table_q [Rows];
  always_ff @(posedge clk_i) begin
    if (coef_we_i && coef_chan_i != 2'd3) table_q[{coef_patch_i, coef_chan_i, coef_sel_i}] <= coef_data_i;
  end

  // One global stall, as in the one-sample-per-clock pipes: every stage (and the table read)
  // advances when the output register can take a result.
  logic advance;
  assign advance = !out_valid_o || out_ready_i;

  // Stage 0: the beat being issued, one term per clock.
  logic                   busy_q;
  logic [1:0]             chan_q;
  logic [PatchBits-1:0]   patch_q [4];
  logic [WeightBits-1:0]  w_q [4];
  logic [3:0]             used_q;     // entries that are evaluated
  logic [1:0]             k_q;        // the entry
  logic [TermBits-1:0]    t_q;        // its term: 0 the bias, 1..Terms the products

  logic       last_term, last_entry;
  logic [1:0] k_next;
  always_comb begin
    last_term  = t_q == terms_i;
    last_entry = 1'b1;
    k_next     = k_q;
    for (int j = 3; j >= 0; j--) begin
      if (2'(j) > k_q && used_q[j]) begin
        last_entry = 1'b0;
        k_next     = 2'(j);
      end
    end
  end

  assign in_ready_o = advance && (!busy_q || (last_term && last_entry));

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      busy_q <= 1'b0;
      k_q    <= '0;
      t_q    <= '0;
    end else if (advance) begin
      if (in_valid_i && in_ready_o) begin
        busy_q <= 1'b1;
        k_q    <= '0;
        t_q    <= '0;
      end else if (busy_q) begin
        if (!last_term) begin
          t_q <= t_q + 1'b1;
        end else if (last_entry) begin
          busy_q <= 1'b0;
        end else begin
          k_q <= k_next;
          t_q <= '0;
        end
      end
    end
  end

  always_ff @(posedge clk_i) begin
    if (advance && in_valid_i && in_ready_o) begin
      chan_q <= in_chan_i;
      for (int k = 0; k < 4; k++) begin
        patch_q[k] <= global_i ? '0 : in_patch_i[k*PatchBits +: PatchBits];
        w_q[k]     <= global_i ? ((k == 0) ? WeightBits'(256) : '0) : in_weight_i[k*WeightBits +: WeightBits];
        used_q[k]  <= (k == 0) || (!global_i && in_weight_i[k*WeightBits +: WeightBits] != '0);
      end
    end
  end

  // Stage 1: the table row, read with the term's tag.
  logic                   s1_valid_q, s1_bias_q, s1_last_term_q, s1_first_entry_q, s1_last_entry_q;
  logic [SampleWidth-1:0] s1_x;       // the term's multiplier operand (any for the bias)
  logic [WeightBits-1:0]  s1_w_q;
  logic [CoefWidth-1:0]   s1_row_q;
  logic [1:0]             sel;
  assign sel = (t_q == '0) ? terms_i : 2'(t_q - 1'b1);
  assign x_re_o   = advance && busy_q;
  assign x_term_o = t_q == '0 ? 2'd0 : 2'(t_q - 1'b1);
  assign x_chan_o = chan_q;
  if (XMem) begin : g_xmem
    assign s1_x = x_i;
    logic unused_x;
    assign unused_x = ^in_x_i;
  end else begin : g_xreg
    logic [Terms*SampleWidth-1:0] x_q;
    logic [SampleWidth-1:0]       s1_x_q;
    always_ff @(posedge clk_i) begin
      if (advance && in_valid_i && in_ready_o) x_q <= in_x_i;
      if (x_re_o) s1_x_q <= x_q[x_term_o*SampleWidth +: SampleWidth];
    end
    assign s1_x = s1_x_q;
    logic unused_x;
    assign unused_x = ^x_i;
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) s1_valid_q <= 1'b0;
    else if (advance) s1_valid_q <= busy_q;
  end
  always_ff @(posedge clk_i) begin
    if (advance && busy_q) begin
      s1_row_q         <= table_q[{patch_q[k_q], chan_q, sel}];
      s1_bias_q        <= t_q == '0;
      s1_last_term_q   <= last_term;
      s1_first_entry_q <= k_q == '0;
      s1_last_entry_q  <= last_entry;
      s1_w_q           <= w_q[k_q];
    end
  end

  // Stage 2: the two partial products of a term, or the bias.
  logic                         s2_valid_q, s2_bias_q, s2_last_term_q, s2_first_entry_q, s2_last_entry_q;
  logic [WeightBits-1:0]        s2_w_q;
  logic signed [ProdWidth-1:0]  s2_lo_q, s2_hi_q;
  logic signed [AccWidth-1:0]   s2_b_q;
  logic signed [15:0]           lo, hi;
  assign lo = $signed({1'b0, s1_row_q[LoBits-1:0]});
  assign hi = $signed(s1_row_q[LoBits +: 16]);

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) s2_valid_q <= 1'b0;
    else if (advance) s2_valid_q <= s1_valid_q;
  end
  always_ff @(posedge clk_i) begin
    if (advance && s1_valid_q) begin
      s2_lo_q          <= $signed(s1_x) * lo;
      s2_hi_q          <= $signed(s1_x) * hi;
      s2_b_q           <= AccWidth'($signed(s1_row_q));
      s2_bias_q        <= s1_bias_q;
      s2_last_term_q   <= s1_last_term_q;
      s2_first_entry_q <= s1_first_entry_q;
      s2_last_entry_q  <= s1_last_entry_q;
      s2_w_q           <= s1_w_q;
    end
  end

  // Stage 3: the entry's accumulator. Stage 4 takes acc_k from it the clock after its last term,
  // before the next entry's bias lands in it (both at that clock's edge, and only when advancing).
  logic signed [AccWidth-1:0] acc_q, acc_d;
  logic                       s3_valid_q, s3_first_entry_q, s3_last_entry_q;
  logic [WeightBits-1:0]      s3_w_q;
  assign acc_d = s2_bias_q ? s2_b_q : acc_q + (AccWidth'(s2_hi_q) <<< LoBits) + AccWidth'(s2_lo_q);

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) s3_valid_q <= 1'b0;
    else if (advance) s3_valid_q <= s2_valid_q && s2_last_term_q;
  end
  always_ff @(posedge clk_i) begin
    if (advance && s2_valid_q) begin
      acc_q <= acc_d;
      if (s2_last_term_q) begin
        s3_first_entry_q <= s2_first_entry_q;
        s3_last_entry_q  <= s2_last_entry_q;
        s3_w_q           <= s2_w_q;
      end
    end
  end

  // Stage 4: the shift, of the bits the sample keeps only: acc >>> frac fits B bits when acc's
  // bits from frac + B - 1 up all equal its sign, so a mask of those bits finds the overflow,
  // and the sample is acc[frac +: SampleWidth]. frac and frac + B - 1 are functions of the
  // configuration (and of which kernel the engine serves), registered: they are stable from
  // before a beat is taken until its last entry has left stage 4 (the caller changes frac_i
  // between passes only, when the engine is empty), and a beat reaches stage 4 three clocks
  // after it is taken.
  localparam int unsigned KBits = $clog2(AccWidth + 1);
  logic                          s4_valid_q, s4_first_entry_q, s4_last_entry_q, s4_over_q, s4_neg_q;
  logic [WeightBits-1:0]         s4_w_q;
  logic signed [SampleWidth-1:0] s4_shifted_q;
  logic [4:0]                    frac_q;
  logic [KBits-1:0]              over_at_q;  // frac + B - 1
  logic [AccWidth-1:0]           over_mask;
  always_ff @(posedge clk_i) begin
    frac_q    <= frac_i;
    over_at_q <= KBits'(frac_i) + KBits'(bit_depth_i) - 1'b1;
  end
  assign over_mask = {AccWidth{1'b1}} << over_at_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) s4_valid_q <= 1'b0;
    else if (advance) s4_valid_q <= s3_valid_q;
  end
  always_ff @(posedge clk_i) begin
    if (advance && s3_valid_q) begin
      s4_shifted_q     <= SampleWidth'(acc_q >>> frac_q);
      s4_over_q        <= ((acc_q ^ {AccWidth{acc_q[AccWidth-1]}}) & over_mask) != '0;
      s4_neg_q         <= acc_q[AccWidth-1];
      s4_first_entry_q <= s3_first_entry_q;
      s4_last_entry_q  <= s3_last_entry_q;
      s4_w_q           <= s3_w_q;
    end
  end

  // Stage 4b: saturate to B bits: -2^(B-1) and 2^(B-1) - 1 from a mask of the bits from B - 1
  // up (B <= SampleWidth), a function of the configuration.
  logic [SampleWidth-1:0]        sample_min;  // -2^(B-1)
  logic signed [SampleWidth-1:0] sample_max, y;  // 2^(B-1) - 1
  logic                          s4b_valid_q, s4b_first_entry_q, s4b_last_entry_q;
  logic [WeightBits-1:0]         s4b_w_q;
  logic signed [SampleWidth-1:0] s4b_y_q;
  assign sample_min = {SampleWidth{1'b1}} << (bit_depth_i - 5'd1);
  assign sample_max = ~sample_min;
  assign y = !s4_over_q ? s4_shifted_q : (s4_neg_q ? sample_min : sample_max);

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) s4b_valid_q <= 1'b0;
    else if (advance) s4b_valid_q <= s4_valid_q;
  end
  always_ff @(posedge clk_i) begin
    if (advance && s4_valid_q) begin
      s4b_y_q           <= y;
      s4b_first_entry_q <= s4_first_entry_q;
      s4b_last_entry_q  <= s4_last_entry_q;
      s4b_w_q           <= s4_w_q;
    end
  end

  // Stage 5: weight the entry (the third multiplier).
  logic                            s5_valid_q, s5_first_entry_q, s5_last_entry_q;
  logic signed [WeightedWidth-1:0] s5_wy_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) s5_valid_q <= 1'b0;
    else if (advance) s5_valid_q <= s4b_valid_q;
  end
  always_ff @(posedge clk_i) begin
    if (advance && s4b_valid_q) begin
      s5_wy_q          <= WeightedWidth'(s4b_y_q) * $signed({1'b0, s4b_w_q});
      s5_first_entry_q <= s4b_first_entry_q;
      s5_last_entry_q  <= s4b_last_entry_q;
    end
  end

  // Stage 6: the weighted sum over the beat's entries, rounded, into the output register.
  logic signed [SumWidth-1:0] sum_q, sum_d;
  assign sum_d = (s5_first_entry_q ? SumWidth'(128) : sum_q) + SumWidth'(s5_wy_q);

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      out_valid_o <= 1'b0;
      out_data_o  <= '0;
    end else if (advance) begin
      out_valid_o <= s5_valid_q && s5_last_entry_q;
      if (s5_valid_q && s5_last_entry_q) out_data_o <= SampleWidth'(sum_d >>> 8);
    end
  end
  always_ff @(posedge clk_i) begin
    if (advance && s5_valid_q) sum_q <= sum_d;
  end

  // Entry 0 is always evaluated first, only used entries are issued, and a beat has at least one
  // product (terms_i is configuration, stable while beats are in flight).
  `GV_ASSERT(FirstEntryUsed, !busy_q || used_q[0])
  `GV_ASSERT(EntryUsed, !busy_q || used_q[k_q])
  `GV_ASSERT(TermsKnown, terms_i != 2'd0)
  // frac_i and bit_depth_i change only while no beat is in the engine (frac_q, over_at_q).
  `GV_ASSERT(FracStable, !(busy_q || s1_valid_q || s2_valid_q || s3_valid_q) ||
                         (frac_q == frac_i && over_at_q == KBits'(frac_i) + KBits'(bit_depth_i) - 1'b1))
  // The caller's side: the table is written only while no beat reads it (checked in the
  // co-simulations; the formal harnesses leave the write port free, so the proofs skip it).
`ifndef FORMAL
  `GV_ASSERT(TableWriteWhenIdle, !(coef_we_i && (busy_q || s1_valid_q)))
`endif

endmodule
