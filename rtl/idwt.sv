// Kernel `idwt`: the line engine of the inverse wavelet transform (docs/bitstream.md §5). It
// synthesises odd-length lines x[0..g-1] (g = 2m + 1, s[i] = x[2i], d[i] = x[2i+1]) by integer
// lifting:
//   s'[i] = clamp(s[i] - U(d, i)) for i = 0..m, then d'[i] = clamp(d[i] + P(s', i)) for i = 0..m-1,
// with the whole-sample symmetric extension of §5.2 and the datapath clamp of §5.3. A 2-D level
// is every column of the level grid through this engine, then every row (§5.4); the decoder core
// streams the lines. Mirrors model/idwt.cpp.
//
// Streaming, without line memory: lines arrive in order, and each lifting step reads only a few
// neighbours (U reads d[i-2..i+1], P reads s'[i-1..i+2]), so the engine keeps a short ring of raw
// samples and one of updated s' samples. Three pointers walk the lines: the input, the update
// (one s' per clock once its taps have arrived) and the output (one sample per clock, in order,
// d'[i] as soon as s'[i+2] exists). The extension at a line's ends reads mirrored positions,
// which lie inside the rings. Two lines may be in flight, so a line's tail drains while the next
// line loads.
`include "gv_assert.svh"

module idwt #(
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

  localparam int unsigned AccWidth = DataWidth + 6;
  localparam int unsigned RawDepth = 16;  // raw samples: the update's s[i] - 4 .. + 11
  localparam int unsigned DDepth = 16;    // d[i] waiting for the output
  localparam int unsigned SDepth = 16;    // s' samples: the output's s'[i-1] .. + 15
  localparam int unsigned PtrBits = 8;    // global positions, compared by difference

  typedef logic [PtrBits-1:0] ptr_t;

  // ------------------------------------------------------------------------------------------
  // Rings and line descriptors (up to two lines in flight; four slots so pointers never alias).
  (* ram_style = "block", no_rw_check *) logic signed [DataWidth-1:0] raw_q [RawDepth];
  (* ram_style = "block" *) logic signed [DataWidth-1:0] sv_q [SDepth];
  logic [LenBits-1:0]          dm_q [4];     // m of each line
  ptr_t                        drb_q [4];    // global raw position of its x[0]
  ptr_t                        dsb_q [4];    // global s' position of its s'[0]
  logic [1:0]                  in_ptr_q, c_ptr_q, o_ptr_q;  // next line to open / update / emit
  logic [LenBits-1:0]          ipos_q;       // input position in the open line
  logic [LenBits-1:0]          iu_q;         // next s' index of the update line
  logic [LenBits-1:0]          opos_q;       // output position in the emit line
  ptr_t                        wp_q, sp_q;   // global raw / s' write positions

  // The symmetric extension of §5.2 near step i of a line with m: whole-sample into s[0..m],
  // half-sample into d[0..m-1]. Reflections only happen within three samples of an end, so the
  // taps' offsets depend only on a = min(i, 3) and e = min(m - i, 3): the tables below are the
  // extension rule evaluated on the stand-in line i = a, m = a + e (which reflects exactly as
  // the real line does), as ring offsets. taps_d: raw offsets 2 (mirror_d(i + k) - i) + 1 of
  // d[i-2], d[i-1], d[i], d[i+1] from s[i], mod 16; taps_s: s' offsets mirror_s(i + k) - i of
  // s'[i-1] .. s'[i+2], mod 16; tap k in bits [4k +: 4]. Constant tables keep the
  // extension off the critical path.
  function automatic logic [15:0] taps_d(input logic [3:0] ae);
    unique case (ae)
      4'd1: taps_d = {4'd1, 4'd1, 4'd1, 4'd1};
      4'd2: taps_d = {4'd3, 4'd1, 4'd1, 4'd3};
      4'd3: taps_d = {4'd3, 4'd1, 4'd1, 4'd3};
      4'd4: taps_d = {4'd15, 4'd15, 4'd15, 4'd15};
      4'd5: taps_d = {4'd1, 4'd1, 4'd15, 4'd15};
      4'd6: taps_d = {4'd3, 4'd1, 4'd15, 4'd15};
      4'd7: taps_d = {4'd3, 4'd1, 4'd15, 4'd15};
      4'd8: taps_d = {4'd13, 4'd15, 4'd15, 4'd13};
      4'd9: taps_d = {4'd1, 4'd1, 4'd15, 4'd13};
      4'd10: taps_d = {4'd3, 4'd1, 4'd15, 4'd13};
      4'd11: taps_d = {4'd3, 4'd1, 4'd15, 4'd13};
      4'd12: taps_d = {4'd13, 4'd15, 4'd15, 4'd13};
      4'd13: taps_d = {4'd1, 4'd1, 4'd15, 4'd13};
      4'd14: taps_d = {4'd3, 4'd1, 4'd15, 4'd13};
      4'd15: taps_d = {4'd3, 4'd1, 4'd15, 4'd13};
      default: taps_d = '0;  // a = e = 0: m = 0, not a line
    endcase
  endfunction
  function automatic logic [15:0] taps_s(input logic [3:0] ae);
    unique case (ae)
      4'd1: taps_s = {4'd0, 4'd1, 4'd0, 4'd1};
      4'd2: taps_s = {4'd2, 4'd1, 4'd0, 4'd1};
      4'd3: taps_s = {4'd2, 4'd1, 4'd0, 4'd1};
      4'd4: taps_s = {4'd0, 4'd15, 4'd0, 4'd15};
      4'd5: taps_s = {4'd0, 4'd1, 4'd0, 4'd15};
      4'd6: taps_s = {4'd2, 4'd1, 4'd0, 4'd15};
      4'd7: taps_s = {4'd2, 4'd1, 4'd0, 4'd15};
      4'd8: taps_s = {4'd14, 4'd15, 4'd0, 4'd15};
      4'd9: taps_s = {4'd0, 4'd1, 4'd0, 4'd15};
      4'd10: taps_s = {4'd2, 4'd1, 4'd0, 4'd15};
      4'd11: taps_s = {4'd2, 4'd1, 4'd0, 4'd15};
      4'd12: taps_s = {4'd14, 4'd15, 4'd0, 4'd15};
      4'd13: taps_s = {4'd0, 4'd1, 4'd0, 4'd15};
      4'd14: taps_s = {4'd2, 4'd1, 4'd0, 4'd15};
      4'd15: taps_s = {4'd2, 4'd1, 4'd0, 4'd15};
      default: taps_s = '0;
    endcase
  endfunction
  function automatic logic [1:0] sat3(input logic [LenBits-1:0] v);
    sat3 = v > LenBits'(3) ? 2'd3 : v[1:0];
  endfunction

  // The clamp, registered: bit_depth_i is configuration, stable while lines stream.
  logic signed [AccWidth-1:0] lim_hi, lim_lo;
  always_ff @(posedge clk_i) begin
    lim_hi <= (AccWidth'(1) <<< (bit_depth_i + 5'd7)) - 1;
    lim_lo <= -(AccWidth'(1) <<< (bit_depth_i + 5'd7));
  end

  function automatic logic signed [DataWidth-1:0] fit(input logic signed [AccWidth-1:0] v,
                                                      input logic signed [AccWidth-1:0] lo,
                                                      input logic signed [AccWidth-1:0] hi);
    if (v < lo) fit = DataWidth'(lo);
    else if (v > hi) fit = DataWidth'(hi);
    else fit = DataWidth'(v);
  endfunction

  localparam int unsigned RawIdx = $clog2(RawDepth);
  localparam int unsigned SIdx = $clog2(SDepth);

  // ------------------------------------------------------------------------------------------
  // Input: opens a line at its first sample.
  logic       in_open;  // a line is partly loaded
  logic [1:0] in_cur;   // that line
  logic [1:0] in_flight;
  assign in_open   = ipos_q != '0;
  assign in_cur    = in_ptr_q - 2'd1;
  assign in_flight = in_ptr_q - o_ptr_q;

  // Room in the raw ring: the update reads from its s[i] - 3 on (d[i-2]). The output takes its
  // d[i] from a queue of its own, so a line's tail can drain while the next line loads.
  logic emit_any, up_any;
  ptr_t u_raw;
  logic raw_room;
  assign emit_any = o_ptr_q != in_ptr_q;
  assign up_any   = c_ptr_q != in_ptr_q;
  assign u_raw    = drb_q[c_ptr_q] + PtrBits'({iu_q, 1'b0});
  // Registered (a clock late, so with one sample of margin): keeps the ring arithmetic off the
  // input handshake.
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) raw_room <= 1'b0;
    else raw_room <= !up_any || PtrBits'(wp_q - u_raw) < PtrBits'(RawDepth - 5);
  end

  logic signed [DataWidth-1:0] dq_q [DDepth];
  logic [$clog2(DDepth):0]     dq_wr_q, dq_rd_q;
  logic                        dq_room;  // likewise a clock late
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) dq_room <= 1'b0;
    else dq_room <= dq_wr_q - dq_rd_q < ($clog2(DDepth)+1)'(DDepth - 1);
  end

  logic [LenBits-1:0] g_in;  // length of the line being loaded
  assign g_in = in_open ? LenBits'({dm_q[in_cur], 1'b1}) : len_i;

  logic in_go;
  assign in_ready_o = raw_room && dq_room && (in_open || in_flight < 2'd2);
  assign in_go      = in_valid_i && in_ready_o;

  // ------------------------------------------------------------------------------------------
  // Update: s'[iu] of line c_ptr once its taps have arrived. u_a_q/u_e_q are min(i, 3) and
  // min(m - i, 3) of the step, registered from the next state (u_ok_q: from a line already open).
  logic [LenBits-1:0] cm;
  logic [RawIdx-1:0]  crb;  // ring index of the update line's x[0]
  logic [LenBits:0]   c_arrived, c_need;
  logic [1:0]         u_a_q, u_e_q;
  logic               u_ok_q;
  assign cm        = dm_q[c_ptr_q];
  assign crb       = drb_q[c_ptr_q][RawIdx-1:0];
  assign c_arrived = (in_open && c_ptr_q == in_cur) ? (LenBits+1)'(ipos_q) : (LenBits+1)'({cm, 1'b1});
  // Highest raw position step i reads: d[min(i+1, m-1)] and s[i].
  always_comb begin
    logic [LenBits:0] i2;
    i2 = (LenBits+1)'({iu_q, 1'b0});
    if (u_e_q >= 2'd2) c_need = i2 + 3;
    else if (u_e_q == 2'd1) c_need = i2 + 1;
    else c_need = i2;
  end

  // Room in the s' ring: the output may still read from its s'[i-1] on.
  logic               o_started;  // the emit line has s' values
  ptr_t               o_sv, o_sv_q;
  logic               o_ok_q;
  logic [LenBits-1:0] oi;
  logic               sv_room;
  assign oi        = opos_q >> 1;
  assign o_started = o_ptr_q != c_ptr_q || iu_q != '0;
  assign o_sv      = dsb_q[o_ptr_q] + (oi == '0 ? PtrBits'(oi) : PtrBits'(oi - 1'b1));
  always_ff @(posedge clk_i or negedge rst_ni) begin  // a clock late, with one s' of margin
    if (!rst_ni) sv_room <= 1'b0;
    else sv_room <= !emit_any || !o_ok_q || PtrBits'(sp_q - o_sv_q) < PtrBits'(SDepth - 2);
  end

  logic up_go;
  assign up_go = up_any && u_ok_q && c_arrived > c_need && sv_room;

  // Five stages: the taps are read (U1); the tap sums (U2); the update term (U3); s[i] minus it
  // (U4); clamped and written to the ring (U5). sp_w_q counts the s' written, which the output
  // waits for.
  logic                        u1_valid_q, u2_valid_q, u3_valid_q, u4_valid_q;
  logic signed [DataWidth-1:0] u1_t_q [5];   // d[i-2], d[i-1], d[i], d[i+1], s[i]
  logic [SIdx-1:0]             u1_at_q, u2_at_q, u3_at_q, u4_at_q;
  logic signed [AccWidth-1:0]  u2_p_q, u2_q_q, u2_s_q, u3_s_q, u3_upd_q, u4_v_q;
  ptr_t                        sp_w_q;

  // ------------------------------------------------------------------------------------------
  // Output: x'[opos] of line o_ptr: s'[i] at even positions, d'[i] at odd ones. Five stages
  // advancing together when the output register is free: the taps are read (O1), the tap sums
  // (O2), the predict term (O3), d[i] plus it (O4), the clamped d' (or the s') registered as the
  // output (O5).
  logic [LenBits-1:0] om;
  logic [SIdx-1:0]    osb;  // ring index of the emit line's s'[0]
  logic [1:0]         o_a_q, o_e_q;  // min(i, 3), min(m - i, 3) of the output position
  logic [1:0]         o_e1_q;        // min(m - i - 1, 3): o_e_q of the next i
  assign om  = dm_q[o_ptr_q];
  assign osb = dsb_q[o_ptr_q][SIdx-1:0];

  // The s' the output needs, counted from its oldest (o_sv), must be written: s'[i] for even
  // positions, up to s'[min(i+2, m)] for odd ones. Registered: o_avail_q says whether the
  // position the output is at has its s' (computed a clock early for both the current position
  // and its successor, the go signal choosing; conservative, as sp_w_q only grows).
  function automatic logic avail(input logic started, input ptr_t osv, input ptr_t written,
                                 input logic odd, input logic first, input logic [1:0] e);
    logic [2:0] need, top;
    top   = e >= 2'd2 ? 3'd2 : 3'(e);
    need  = (odd ? top : 3'd0) + (first ? 3'd0 : 3'd1);
    avail = started && PtrBits'(written - osv) > PtrBits'(need);
  endfunction
  logic o_avail_q, o_avail;
  assign o_avail = o_avail_q;

  logic advance, out_go;
  logic o1_valid_q, o2_valid_q, o3_valid_q, o4_valid_q, o1_odd_q, o2_odd_q, o3_odd_q, o4_odd_q;
  logic signed [DataWidth-1:0] o1_t_q [5];  // s'[i-1], s'[i], s'[i+1], s'[i+2], d[i]
  logic signed [AccWidth-1:0]  o2_p_q, o2_q_q, o2_d_q, o3_d_q, o3_prd_q, o4_v_q;
  logic signed [DataWidth-1:0] o2_s_q, o3_s_q, o4_s_q;
  // The pipeline advances while the two-entry output queue has room, so out_ready_i reaches
  // only the queue.
  logic signed [DataWidth-1:0] oq_q [2];
  logic [1:0]           oq_n_q;
  logic                 oq_rd_q, oq_wr_q, oq_push, oq_pop;
  assign advance     = oq_n_q != 2'd2;
  assign oq_push     = advance && o4_valid_q;
  assign oq_pop      = out_valid_o && out_ready_i;
  assign out_valid_o = oq_n_q != 2'd0;
  assign out_data_o  = oq_q[oq_rd_q];
  assign out_go  = o_avail && advance;

  // ------------------------------------------------------------------------------------------
  // The lifting arithmetic (§5.1): 9 = 8 + 1, no multiplier.
  function automatic logic signed [AccWidth-1:0] x9(input logic signed [AccWidth-1:0] v);
    x9 = (v <<< 3) + v;
  endfunction

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      in_ptr_q    <= '0;
      c_ptr_q     <= '0;
      o_ptr_q     <= '0;
      ipos_q      <= '0;
      iu_q        <= '0;
      opos_q      <= '0;
      wp_q        <= '0;
      sp_q        <= '0;
      sp_w_q      <= '0;
      dq_wr_q     <= '0;
      dq_rd_q     <= '0;
      u1_valid_q  <= 1'b0;
      u2_valid_q  <= 1'b0;
      u3_valid_q  <= 1'b0;
      u4_valid_q  <= 1'b0;
      o1_valid_q  <= 1'b0;
      o2_valid_q  <= 1'b0;
      o3_valid_q  <= 1'b0;
      o4_valid_q  <= 1'b0;
      oq_n_q      <= '0;
      oq_rd_q     <= 1'b0;
      oq_wr_q     <= 1'b0;
    end else begin
      if (in_go) begin
        wp_q <= wp_q + 1'b1;
        if (!in_open) in_ptr_q <= in_ptr_q + 1'b1;
        ipos_q <= ipos_q + 1'b1 == g_in ? '0 : ipos_q + 1'b1;
        if (ipos_q[0]) dq_wr_q <= dq_wr_q + 1'b1;
      end
      if (out_go && opos_q[0]) dq_rd_q <= dq_rd_q + 1'b1;
      if (up_go) begin
        sp_q    <= sp_q + 1'b1;
        iu_q    <= iu_succ;
        c_ptr_q <= c_succ;
      end
      u1_valid_q <= up_go;
      u2_valid_q <= u1_valid_q;
      u3_valid_q <= u2_valid_q;
      u4_valid_q <= u3_valid_q;
      if (u4_valid_q) sp_w_q <= sp_w_q + 1'b1;
      if (out_go) begin
        opos_q  <= o_last ? '0 : opos_q + 1'b1;
        o_ptr_q <= o_succ;
      end
      oq_n_q <= oq_n_q + 2'(oq_push) - 2'(oq_pop);
      if (oq_push) oq_wr_q <= !oq_wr_q;
      if (oq_pop) oq_rd_q <= !oq_rd_q;
      if (advance) begin
        o1_valid_q  <= out_go;
        o2_valid_q  <= o1_valid_q;
        o3_valid_q  <= o2_valid_q;
        o4_valid_q  <= o3_valid_q;
      end
    end
  end

  // The distances to the line ends of the next update step and output position, for the
  // mirrored taps: both successors are computed from registers and the go signal only selects,
  // which keeps the handshakes off this path. A line opened at this edge is picked up a clock
  // later (u_ok_q), before its first step can issue.
  logic               u_last, o_last;   // this step / position is its line's last
  logic [1:0]         c_succ, o_succ;
  logic [LenBits-1:0] iu_succ, oi_succ;
  logic [LenBits-1:0] u_rem_q, o_rem_q;  // m - i of the step and of the output position
  assign u_last  = u_e_q == 2'd0;
  assign c_succ  = u_last ? c_ptr_q + 1'b1 : c_ptr_q;
  assign iu_succ = u_last ? '0 : iu_q + 1'b1;
  assign o_last  = o_e_q == 2'd0 && !opos_q[0];
  assign o_succ  = o_last ? o_ptr_q + 1'b1 : o_ptr_q;
  assign oi_succ = o_last ? '0 : (opos_q + 1'b1) >> 1;
  always_ff @(posedge clk_i) begin
    logic [LenBits-1:0] ur, orr;
    // Advancing uses the registered distance; staying recomputes it, so a descriptor written
    // since is picked up.
    logic [LenBits-1:0] ur_go, or_go;
    ur_go = u_last ? dm_q[c_succ] : u_rem_q - 1'b1;
    or_go = o_last ? dm_q[o_succ] : (opos_q[0] ? o_rem_q - 1'b1 : o_rem_q);
    ur    = cm - iu_q;
    orr   = om - oi;
    u_rem_q <= up_go ? ur_go : ur;
    o_rem_q <= out_go ? or_go : orr;
    u_a_q   <= up_go ? sat3(iu_succ) : sat3(iu_q);
    u_e_q   <= up_go ? sat3(ur_go) : sat3(ur);
    u_ok_q  <= (up_go ? c_succ : c_ptr_q) != in_ptr_q;
    o_a_q   <= out_go ? sat3(oi_succ) : sat3(oi);
    o_e_q   <= out_go ? sat3(or_go) : sat3(orr);
    o_e1_q  <= out_go ? sat3(or_go - 1'b1) : sat3(orr - 1'b1);
  end
  // o_sv_q (declared above): the output's oldest s' (o_sv) as a register, valid when o_ok_q
  // (its line had started when it was computed); staying recomputes it from the descriptor.
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      o_avail_q <= 1'b0;
      o_ok_q    <= 1'b0;
      o_sv_q    <= '0;
    end else if (out_go) begin
      logic ok;
      ptr_t osv;
      ok  = o_last ? o_succ != in_ptr_q && (o_succ != c_ptr_q || iu_q != '0) : o_ok_q;
      osv = o_last ? dsb_q[o_succ] : (opos_q[0] && oi != '0 ? o_sv_q + 1'b1 : o_sv_q);
      o_ok_q    <= ok;
      o_sv_q    <= osv;
      o_avail_q <= avail(ok, osv, sp_w_q, !o_last && !opos_q[0], oi_succ == '0,
                         o_last ? sat3(dm_q[o_succ]) : (opos_q[0] ? o_e1_q : o_e_q));
    end else begin
      o_ok_q    <= emit_any && o_started;
      o_sv_q    <= o_sv;
      o_avail_q <= avail(o_ok_q, o_sv_q, sp_w_q, opos_q[0], oi == '0, o_e_q);
    end
  end

  // The rings' read positions: the update's s[i] and its taps, the output's s'[i] and its taps.
  logic [RawIdx-1:0] up_at;
  logic [SIdx-1:0]   o_at;
  logic [15:0]       up_td, o_ts;
  assign up_at = crb + RawIdx'({iu_q, 1'b0});
  assign up_td = taps_d({u_a_q, u_e_q});
  assign o_at  = osb + SIdx'(oi);
  assign o_ts  = taps_s({o_a_q, o_e_q});

  always_ff @(posedge clk_i) begin
    if (in_go) begin
      raw_q[wp_q[RawIdx-1:0]] <= in_data_i;
      if (ipos_q[0]) dq_q[dq_wr_q[$clog2(DDepth)-1:0]] <= in_data_i;
      if (!in_open) begin
        dm_q[in_ptr_q]  <= (len_i - 1'b1) >> 1;
        drb_q[in_ptr_q] <= wp_q;
      end
    end
    // Update pipeline.
    if (up_go) begin
      for (int k = 0; k < 4; k++)  // d[i-2], d[i-1], d[i], d[i+1]
        u1_t_q[k] <= raw_q[up_at + up_td[4*k +: 4]];
      u1_t_q[4] <= raw_q[up_at];
      u1_at_q   <= sp_q[SIdx-1:0];
      if (iu_q == '0) dsb_q[c_ptr_q] <= sp_q;
    end
    if (u1_valid_q) begin  // U = (d[i-1] + d[i] + 2) >> 2, or (9(d[i-1] + d[i]) - d[i-2] - d[i+1] + 16) >> 5
      u2_p_q  <= AccWidth'(u1_t_q[1]) + AccWidth'(u1_t_q[2]);
      u2_q_q  <= filter_i == 2'd2 ? AccWidth'(16) - AccWidth'(u1_t_q[0]) - AccWidth'(u1_t_q[3]) : AccWidth'(2);
      u2_s_q  <= AccWidth'(u1_t_q[4]);
      u2_at_q <= u1_at_q;
    end
    if (u2_valid_q) begin
      u3_upd_q <= filter_i == 2'd2 ? (x9(u2_p_q) + u2_q_q) >>> 5 : (u2_p_q + u2_q_q) >>> 2;
      u3_s_q   <= u2_s_q;
      u3_at_q  <= u2_at_q;
    end
    if (u3_valid_q) begin
      u4_v_q  <= u3_s_q - u3_upd_q;
      u4_at_q <= u3_at_q;
    end
    if (u4_valid_q) sv_q[u4_at_q] <= fit(u4_v_q, lim_lo, lim_hi);
    // Output pipeline.
    if (advance) begin
      if (out_go) begin
        for (int k = 0; k < 4; k++)  // s'[i-1], s'[i], s'[i+1], s'[i+2]
          o1_t_q[k] <= sv_q[o_at + o_ts[4*k +: 4]];
        o1_t_q[4] <= dq_q[dq_rd_q[$clog2(DDepth)-1:0]];
        o1_odd_q  <= opos_q[0];
      end
      if (o1_valid_q) begin  // P = (s'[i] + s'[i+1]) >> 1, or (9(s'[i] + s'[i+1]) - s'[i-1] - s'[i+2] + 8) >> 4
        o2_p_q   <= AccWidth'(o1_t_q[1]) + AccWidth'(o1_t_q[2]);
        o2_q_q   <= AccWidth'(8) - AccWidth'(o1_t_q[0]) - AccWidth'(o1_t_q[3]);
        o2_d_q   <= AccWidth'(o1_t_q[4]);
        o2_s_q   <= o1_t_q[1];
        o2_odd_q <= o1_odd_q;
      end
      if (o2_valid_q) begin
        o3_prd_q <= filter_i == 2'd0 ? o2_p_q >>> 1 : (x9(o2_p_q) + o2_q_q) >>> 4;
        o3_d_q   <= o2_d_q;
        o3_s_q   <= o2_s_q;
        o3_odd_q <= o2_odd_q;
      end
      if (o3_valid_q) begin
        o4_v_q   <= o3_d_q + o3_prd_q;
        o4_s_q   <= o3_s_q;
        o4_odd_q <= o3_odd_q;
      end
      if (o4_valid_q) oq_q[oq_wr_q] <= o4_odd_q ? fit(o4_v_q, lim_lo, lim_hi) : o4_s_q;
    end
  end

  // Port protocol (gv_assert.svh): a result is held, unchanged, until it is taken; the caller
  // holds its input likewise.
  `GV_HANDSHAKE(Out, out_valid_o, out_ready_i, out_data_o)
  `GV_HANDSHAKE(In, in_valid_i, in_ready_o, in_data_i)

  // The raw ring is never read where it is written in the same clock (the update waits for its
  // taps, and the ring is deep enough that the input never reaches a sample still to be read),
  // so its memory needs no collision logic (no_rw_check on raw_q). Checked in every
  // co-simulation; left out of the bounded proof of rtl/formal/idwt_fv.sv, which it slows past
  // 15 minutes. The same check on the s' and d rings fails (the core's streams read them where
  // they are being written), so they keep their collision logic.
  logic raw_meet;
  always_comb begin
    raw_meet = up_at == wp_q[RawIdx-1:0];
    for (int k = 0; k < 4; k++) raw_meet = raw_meet || RawIdx'(up_at + up_td[4*k +: 4]) == wp_q[RawIdx-1:0];
  end
`ifndef FORMAL
  `GV_ASSERT(RawReadMeetsNoWrite, !(in_go && up_go && raw_meet))
`endif

endmodule
