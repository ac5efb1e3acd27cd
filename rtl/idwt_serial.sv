// Kernel `idwt` in its low-area form (the decoder core's Serial = 1): the same line engine as
// idwt.sv, port for port and bit for bit (docs/bitstream.md §5, model/idwt.cpp), at about half a
// sample per clock (a line of 2m + 1 samples takes about 3m + 20 clocks) instead of one, which
// the low-area core's single memory port (one read and one write per sample of an idwt pass)
// never outruns.
//
// A line x[0..g-1] (g = 2m + 1, s[i] = x[2i], d[i] = x[2i+1]) is loaded whole into one half of
// two ping-pong line buffers (s and d apart) while the other half's line is computed:
//   U: s'[i] = clamp(s[i] - U(d, i)) for i = 0..m, into the s' buffer;
//   P: the output in order, s'[i], then d'[i] = clamp(d[i] + P(s', i)) for i < m.
// Each phase reads its taps in order, one new tap per step (d[md(i + 1)] for U, s'[ms(i + 2)]
// for P; md and ms are the half- and whole-sample symmetric extensions of §5.2), into a
// four-tap window, and one shared datapath does every step's arithmetic: the tap sums (A1), the
// weighted sum scaled to a shift of 5 (A2), the target scaled likewise plus or minus it (A3),
// clamped to the datapath range of §5.3 (A4). The target is folded in before one fixed shift,
// exactly: with w the weighted sum, r its rounding, n its shift (5, 2, 4, 1), >> the floor and
// k = 2^(5-n),
//   U: t - ((w + r) >> n) = (32 t + k (2^n - 1 - r) - k w) >> 5,   P: t + ((w + r) >> n) = (32 t + k r + k w) >> 5,
// so the target needs no copy past A2, no adder of its own, and no step has a shift of its own. The whole compute side advances together, when the output
// register is free; the input side fills the other half meanwhile.
`include "gv_assert.svh"

module idwt_serial #(
  parameter int unsigned DataWidth = 24,  // B + 8: the datapath of §5.3
  parameter int unsigned LenBits = 13     // lines up to 2^LenBits - 1 samples
) (
  input  logic                        clk_i,
  input  logic                        rst_ni,
  input  logic [1:0]                  filter_i,     // 0 LeGall 5/3, 1 DD 9/7, 2 DD 13/7
  input  logic [4:0]                  bit_depth_i,  // B: the clamp is [-2^(B+7), 2^(B+7) - 1]
  input  logic [LenBits-1:0]          len_i,        // g of the line, odd, >= 3; read at its first sample
  input  logic                        in_valid_i,
  output logic                        in_ready_o,
  input  logic signed [DataWidth-1:0] in_data_i,
  output logic                        out_valid_o,
  input  logic                        out_ready_i,
  output logic signed [DataWidth-1:0] out_data_o
);

  localparam int unsigned AccWidth = DataWidth + 8;  // 32 t plus or minus 2 (9 (t1 + t2) - t0 - t3)
  localparam int unsigned HalfBits = LenBits - 1;  // m + 1 <= 2^HalfBits entries of s per line
  localparam int unsigned IdxBits = LenBits + 1;   // signed tap positions -2 .. m + 2

  typedef logic [HalfBits-1:0] hidx_t;
  typedef logic signed [IdxBits-1:0] pos_t;

  // ------------------------------------------------------------------------------------------
  // Line buffers: s and d of two lines ({half, index}), and the s' of the line being computed.
  // Each is written by one side and read by the other (the input fills the half the compute is
  // not reading; the s' buffer is read only after the U phase has written it), so no read ever
  // meets a write (assertion below) and the memories need no collision logic.
  (* no_rw_check *) logic signed [DataWidth-1:0] s_mem [2 << HalfBits];
  (* no_rw_check *) logic signed [DataWidth-1:0] d_mem [2 << HalfBits];
  (* no_rw_check *) logic signed [DataWidth-1:0] sp_mem [1 << HalfBits];
  logic [HalfBits-1:0] m_q [2];  // m of each half's line
  logic [1:0]          full_q;   // the half holds a whole line not yet computed

  // ------------------------------------------------------------------------------------------
  // Input: sample ipos of the line in half lh_q.
  logic               lh_q;
  logic [LenBits-1:0] ipos_q;
  logic [LenBits-1:0] in_last;  // g - 1 of the line being loaded
  logic               in_go;
  assign in_last    = ipos_q == '0 ? len_i - 1'b1 : LenBits'({m_q[lh_q], 1'b0});
  assign in_ready_o = !full_q[lh_q];
  assign in_go      = in_valid_i && in_ready_o;

  // ------------------------------------------------------------------------------------------
  // Compute: the line in half ch_q. A phase walks reads r = 0 .. m + 3: tap k = r - 2 (U: d) or
  // r - 1 (P: s'), and from r = 3 the step i = r - 3 (U: s[i]; P: d[i], for i < m). U reads one
  // tap a clock; P every other clock (each step emits s'[i] and d'[i]). Between them the
  // datapath drains, so P's first tap is in the s' buffer.
  typedef enum logic [1:0] {C_IDLE, C_U, C_DRAIN, C_P} cstate_e;
  cstate_e             cst_q;
  logic                ch_q;
  logic [LenBits-1:0]  r_q;       // the phase's read counter
  logic                sub_q;     // P: 0 reads (and issues d'[i-1]), 1 waits (and emits s'[i])
  logic [2:0]          drain_q;
  logic                adv;       // the compute side advances

  // The phase's tap position k (r - 2 for U, r - 1 for P) and step i (r - 3) are counters of
  // their own, and the extensions of §5.2 at a line's ends (half-sample for d, whole-sample for
  // s'; a line with m = 1 reflects twice) compare k with constants of the line, so that no
  // adder lies between the counters and the memories' addresses:
  //   md(k) = 1, 0 for k = -2, -1;  m - 1, m - 2 for k = m, m + 1;  0 throughout when m = 1;
  //   ms(k) = 1 for k = -1;         m - 1, m - 2 for k = m + 1, m + 2 (1 when m = 1).
  pos_t  k_q;
  hidx_t ri;                        // the step i = r - 3 (a counter)
  pos_t  cp0_q, cp1_q, cp2_q;       // m, m + 1, m + 2 as positions
  hidx_t cm1_q, cm2_q;              // m - 1, and m - 2 (or 1 when m = 1)
  logic  m1_q;                      // m = 1
  hidx_t md_k, ms_k;
  always_comb begin
    if (m1_q || k_q == -IdxBits'(1)) md_k = '0;
    else if (k_q == -IdxBits'(2)) md_k = HalfBits'(1);
    else if (k_q == cp0_q) md_k = cm1_q;
    else if (k_q == cp1_q) md_k = cm2_q;
    else md_k = HalfBits'(k_q);
    if (k_q == -IdxBits'(1)) ms_k = HalfBits'(1);
    else if (k_q == cp1_q) ms_k = cm1_q;
    else if (k_q == cp2_q) ms_k = cm2_q;
    else ms_k = HalfBits'(k_q);
  end

  logic   is_u, is_p;
  logic   rd_go;       // a read of this phase issues this clock
  logic   step;        // the read has a step (r >= 3)
  logic   last_read;   // r = m + 3
  assign is_u      = cst_q == C_U;
  assign is_p      = cst_q == C_P;
  assign rd_go     = adv && (is_u || (is_p && !sub_q));
  assign step      = r_q >= LenBits'(3);
  assign last_read = k_q == (is_u ? cp1_q : cp2_q);

  // Reads, registered (the memories' own output registers, held while the compute side waits):
  // U reads its tap from d and its target from s, P its tap from s' and its target from d.
  logic signed [DataWidth-1:0] s_rd, d_rd, sp_rd;
  logic signed [DataWidth-1:0] tap_rd, tgt_rd;  // what arrived: the tap; s[i] (U) or d[i] (P)
  hidx_t d_at;
  assign d_at = is_u ? md_k : ri;
  always_ff @(posedge clk_i) begin
    if (rd_go) begin
      s_rd  <= s_mem[{ch_q, ri}];
      d_rd  <= d_mem[{ch_q, d_at}];
      sp_rd <= sp_mem[ms_k];
    end
  end

  // What arrived with the read of the last advancing clock (stage D) goes into the window, with
  // its step's target. The clock after (stage E), a step's operation enters the datapath: U's
  // s'[i], or P's s'[i] (passed through), and a clock later P's d'[i].
  logic                        dv_q, dstep_q, du_q, dlast_q;
  hidx_t                       di_q;
  logic [4*DataWidth-1:0]      win_q;    // taps t0..t3, t_k in bits [k DataWidth +: DataWidth]
  logic signed [DataWidth-1:0] tgt_q;    // s[i] (U) or d[i] (P)
  logic                        ev_q, eu_q, elast_q;
  hidx_t                       ei_q;
  logic                        pend_q;   // P: d'[i] of the step in E waits a clock
  assign tap_rd = du_q ? d_rd : sp_rd;
  assign tgt_rd = du_q ? s_rd : d_rd;

  typedef enum logic [1:0] {OP_U, OP_P, OP_PASS} op_e;
  logic                        a0_valid;
  op_e                         a0_op;
  logic signed [DataWidth-1:0] a0_tgt;
  assign a0_valid = ev_q || pend_q;
  assign a0_op    = pend_q ? OP_P : (eu_q ? OP_U : OP_PASS);
  assign a0_tgt   = a0_op == OP_PASS ? win_q[DataWidth +: DataWidth] : tgt_q;  // PASS: s'[i], tap 1

  // The datapath (§5.1): U = (d[i-1] + d[i] + 2) >> 2, or (9(d[i-1] + d[i]) - d[i-2] - d[i+1] + 16) >> 5;
  // P = (s'[i] + s'[i+1]) >> 1, or (9(s'[i] + s'[i+1]) - s'[i-1] - s'[i+2] + 8) >> 4.
  logic                        a1_v_q, a2_v_q, a3_v_q;
  op_e                         a1_op_q, a2_op_q, a3_op_q;
  hidx_t                       a1_i_q, a2_i_q, a3_i_q;
  logic                        a1_four_q, a2_four_q;
  logic signed [DataWidth:0]   a1_p_q, a1_e_q;          // t1 + t2, t0 + t3
  logic signed [AccWidth-1:0]  a2_sum_q, a3_val_q;
  logic signed [DataWidth-1:0] a1_tgt_q;
  logic                        four;
  function automatic logic signed [DataWidth:0] tap(input logic [4*DataWidth-1:0] w, input int k);
    tap = (DataWidth+1)'($signed(w[k*DataWidth +: DataWidth]));
  endfunction
  assign four = a0_op == OP_U ? filter_i == 2'd2 : filter_i != 2'd0;

  // The clamp: v lies in [-2^(B+7), 2^(B+7) - 1] when its bits from B + 7 up all equal its sign;
  // sat_mask_q marks those bits (B is configuration), and the bounds are its low bits.
  logic [AccWidth-1:0]         sat_mask_q;
  logic signed [DataWidth-1:0] lim_lo, lim_hi;
  always_ff @(posedge clk_i) sat_mask_q <= {AccWidth{1'b1}} << (bit_depth_i + 5'd7);
  assign lim_lo = sat_mask_q[DataWidth-1:0];
  assign lim_hi = ~lim_lo;

  // The target scaled by 32, its rounding term k (2^n - 1 - r) (U) or k r (P) in the five bits
  // below it: U four taps n = 5, r = 16: 15; U two n = 2, r = 2: 8; P four n = 4, r = 8: 16; P two
  // n = 1, r = 0: 0. A passed-through s' is a P step with w = 0 (any r < 2^n leaves t).
  logic [4:0]                  a2_c;
  logic signed [DataWidth-1:0] a2_tgt_q;
  always_comb begin
    unique case ({a2_op_q == OP_U, a2_four_q})
      2'b11:   a2_c = 5'd15;
      2'b10:   a2_c = 5'd8;
      2'b01:   a2_c = 5'd16;
      default: a2_c = 5'd0;
    endcase
  end

  // A4: the clamp (a passed-through s', already in range, is unchanged).
  logic signed [DataWidth-1:0] a4_out;
  always_comb begin
    logic over;
    over   = ((a3_val_q ^ {AccWidth{a3_val_q[AccWidth-1]}}) & sat_mask_q) != '0;
    a4_out = !over ? a3_val_q[DataWidth-1:0] : (a3_val_q[AccWidth-1] ? lim_lo : lim_hi);
  end
  logic signed [AccWidth-1:0] a2_w;   // A3's operand: k w, or 0 for a passed-through s'
  logic signed [AccWidth-1:0] a2_tc;  // 32 t plus the rounding term
  logic signed [AccWidth-1:0] a2_tw;  // the scaled target minus (U) or plus k w
  assign a2_w  = a2_op_q == OP_PASS ? '0 : a2_sum_q;
  assign a2_tc = {(AccWidth-5)'(a2_tgt_q), a2_c};
  assign a2_tw = a2_op_q == OP_U ? a2_tc - a2_w : a2_tc + a2_w;

  logic signed [DataWidth-1:0] out_q;
  logic                        out_valid_q;
  assign adv         = !out_valid_q || out_ready_i;
  assign out_valid_o = out_valid_q;
  assign out_data_o  = out_q;

  always_ff @(posedge clk_i) begin
    if (adv) begin
      if (dv_q) begin
        win_q <= {tap_rd, win_q[DataWidth +: 3*DataWidth]};
        tgt_q <= tgt_rd;
      end
      a1_p_q    <= tap(win_q, 1) + tap(win_q, 2);
      a1_e_q    <= tap(win_q, 0) + tap(win_q, 3);
      a1_four_q <= four;
      a1_op_q   <= a0_op;
      a1_i_q    <= ei_q;
      a1_tgt_q  <= a0_tgt;
      // k w: U four taps k = 1, P four k = 2 (of 9 (t1 + t2) - t0 - t3); U two k = 8, P two k = 16.
      if (a1_four_q) a2_sum_q <= ((AccWidth'(a1_p_q) <<< 3) + AccWidth'(a1_p_q) - AccWidth'(a1_e_q)) <<< (a1_op_q == OP_U ? 0 : 1);
      else a2_sum_q <= AccWidth'(a1_p_q) <<< (a1_op_q == OP_U ? 3 : 4);
      a2_tgt_q  <= a1_tgt_q;
      a2_four_q <= a1_four_q;
      a2_op_q   <= a1_op_q;
      a2_i_q    <= a1_i_q;
      a3_val_q  <= a2_tw >>> 5;
      a3_op_q   <= a2_op_q;
      a3_i_q    <= a2_i_q;
      if (a3_v_q && a3_op_q == OP_U) sp_mem[a3_i_q] <= a4_out;
      if (a3_v_q && a3_op_q != OP_U) out_q <= a4_out;
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      lh_q        <= 1'b0;
      ipos_q      <= '0;
      full_q      <= '0;
      cst_q       <= C_IDLE;
      ch_q        <= 1'b0;
      k_q         <= '0;
      ri          <= '0;
      cp0_q       <= '0;
      cp1_q       <= '0;
      cp2_q       <= '0;
      cm1_q       <= '0;
      cm2_q       <= '0;
      m1_q        <= 1'b0;
      r_q         <= '0;
      sub_q       <= 1'b0;
      drain_q     <= '0;
      dv_q        <= 1'b0;
      dstep_q     <= 1'b0;
      du_q        <= 1'b0;
      dlast_q     <= 1'b0;
      di_q        <= '0;
      ev_q        <= 1'b0;
      eu_q        <= 1'b0;
      elast_q     <= 1'b0;
      ei_q        <= '0;
      pend_q      <= 1'b0;
      a1_v_q      <= 1'b0;
      a2_v_q      <= 1'b0;
      a3_v_q      <= 1'b0;
      out_valid_q <= 1'b0;
    end else begin
      // Input.
      if (in_go) begin
        if (ipos_q == '0) m_q[lh_q] <= HalfBits'((len_i - 1'b1) >> 1);
        if (ipos_q == in_last) begin
          ipos_q       <= '0;
          full_q[lh_q] <= 1'b1;
          lh_q         <= !lh_q;
        end else begin
          ipos_q <= ipos_q + 1'b1;
        end
      end
      // Compute.
      if (adv) begin
        dv_q    <= rd_go;
        dstep_q <= step;
        du_q    <= is_u;
        di_q    <= ri;
        dlast_q <= is_p && last_read;
        ev_q    <= dv_q && dstep_q;
        eu_q    <= du_q;
        ei_q    <= di_q;
        elast_q <= dlast_q;
        pend_q  <= ev_q && !eu_q && !elast_q;  // P's d'[i] follows its s'[i] (none for i = m)
        a1_v_q  <= a0_valid;
        a2_v_q  <= a1_v_q;
        a3_v_q  <= a2_v_q;
        if (a3_v_q && a3_op_q != OP_U) out_valid_q <= 1'b1;
        else if (out_ready_i) out_valid_q <= 1'b0;
        unique case (cst_q)
          C_IDLE: if (full_q[ch_q]) begin
            cst_q <= C_U;
            cp0_q <= IdxBits'(m_q[ch_q]);
            cp1_q <= IdxBits'(m_q[ch_q]) + IdxBits'(1);
            cp2_q <= IdxBits'(m_q[ch_q]) + IdxBits'(2);
            cm1_q <= m_q[ch_q] - 1'b1;
            cm2_q <= m_q[ch_q] == HalfBits'(1) ? HalfBits'(1) : m_q[ch_q] - HalfBits'(2);
            m1_q  <= m_q[ch_q] == HalfBits'(1);
            r_q   <= '0;
            k_q   <= -IdxBits'(2);
            ri    <= -HalfBits'(3);
          end
          C_U: begin
            r_q <= r_q + 1'b1;
            k_q <= k_q + 1'b1;
            ri  <= ri + 1'b1;
            if (last_read) begin
              cst_q   <= C_DRAIN;
              drain_q <= '0;
            end
          end
          C_DRAIN: begin  // the last s' is written by A4 as P's first read issues
            drain_q <= drain_q + 1'b1;
            if (drain_q == 3'd4) begin
              cst_q <= C_P;
              r_q   <= '0;
              k_q   <= -IdxBits'(1);
              ri    <= -HalfBits'(3);
              sub_q <= 1'b0;
            end
          end
          default: begin  // C_P
            sub_q <= !sub_q;
            if (sub_q) begin
              r_q <= r_q + 1'b1;
              k_q <= k_q + 1'b1;
              ri  <= ri + 1'b1;
            end
            if (sub_q && last_read) begin
              cst_q        <= C_IDLE;
              full_q[ch_q] <= 1'b0;  // the input may fill the other half in this clock
              ch_q         <= !ch_q;
            end
          end
        endcase
      end
    end
  end

  always_ff @(posedge clk_i) begin
    if (in_go) begin
      if (ipos_q[0]) d_mem[{lh_q, HalfBits'(ipos_q >> 1)}] <= in_data_i;
      else s_mem[{lh_q, HalfBits'(ipos_q >> 1)}] <= in_data_i;
    end
  end

  // Port protocol (gv_assert.svh): a result is held, unchanged, until it is taken; the caller
  // holds its input likewise.
  `GV_HANDSHAKE(Out, out_valid_o, out_ready_i, out_data_o)
  `GV_HANDSHAKE(In, in_valid_i, in_ready_o, in_data_i)
  // The input fills only a half the compute side is not reading.
  `GV_ASSERT(InputOwnHalf, !(in_go && cst_q != C_IDLE && lh_q == ch_q))

endmodule
