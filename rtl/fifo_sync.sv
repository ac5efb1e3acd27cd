// A synchronous first-word-fall-through FIFO: the decoder core's read-response and stitch-member
// queues (gv_core.sv). Depth is a power of two. Pushing when full (without a pop) or popping when
// empty is the caller's bug, asserted here; the core never does either (its read credits count
// outstanding responses). rtl/formal/fifo_sync_fv.sv proves the queue's invariants.
`include "gv_assert.svh"

module fifo_sync #(
  parameter int unsigned Width = 8,
  parameter int unsigned Depth = 8,
  // 0: the entries in flip-flops, read combinationally (with Depth = 2 as a shift pair: the head
  // always in one register, so there is no read mux). 1: in a memory read synchronously, which
  // Yosys maps to iCE40 EBR: the head is read one clock ahead (the entry after a pop), and a
  // push into the slot being read is forwarded. Same ports, same behaviour.
  parameter bit Ram = 1'b0
) (
  input  logic                   clk_i,
  input  logic                   rst_ni,
  input  logic                   clr_i,   // synchronous flush
  input  logic                   push_i,
  input  logic [Width-1:0]       data_i,
  input  logic                   pop_i,
  output logic [Width-1:0]       data_o,
  output logic                   empty_o,
  output logic                   full_o,
  output logic [$clog2(Depth):0] count_o
);

  localparam int unsigned PtrWidth = $clog2(Depth);

  // Ram = 1 forwards a push into the slot being read, so what the memory returns when a read
  // meets a write is never used: Yosys need not build the logic that would define it.
  (* no_rw_check *) logic [Width-1:0] mem_q [Depth];
  logic [PtrWidth-1:0] rd_q, wr_q;
  logic [PtrWidth:0]   cnt_q;

  assign empty_o = cnt_q == '0;
  assign full_o  = cnt_q == (PtrWidth+1)'(Depth);
  assign count_o = cnt_q;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      rd_q  <= '0;
      wr_q  <= '0;
      cnt_q <= '0;
    end else if (clr_i) begin
      rd_q  <= '0;
      wr_q  <= '0;
      cnt_q <= '0;
    end else begin
      if (push_i) wr_q <= wr_q + 1'b1;
      if (pop_i) rd_q <= rd_q + 1'b1;
      if (push_i && !pop_i) cnt_q <= cnt_q + 1'b1;
      else if (pop_i && !push_i) cnt_q <= cnt_q - 1'b1;
    end
  end

  always_ff @(posedge clk_i) begin  // unread (and removed by synthesis) in the pair form
    if (push_i) mem_q[wr_q] <= data_i;
  end

  if (Ram) begin : g_ram
    logic [PtrWidth-1:0] next_rd;   // the head's slot after this clock
    logic [Width-1:0]    head_q;    // mem_q[next_rd] as the clock edge found it
    logic [Width-1:0]    fwd_q;     // data_i, when it was pushed into that slot
    logic                fwd_sel_q;
    assign next_rd = rd_q + PtrWidth'(pop_i && !clr_i);
    always_ff @(posedge clk_i) begin
      head_q    <= mem_q[clr_i ? '0 : next_rd];
      fwd_q     <= data_i;
      fwd_sel_q <= push_i && wr_q == (clr_i ? '0 : next_rd);
    end
    assign data_o = fwd_sel_q ? fwd_q : head_q;
  end else if (Depth == 2) begin : g_pair
    // Entry 0 is the head: a pop moves entry 1 up; a push fills the first free entry (entry 0
    // when the pop empties it).
    logic [Width-1:0] head_q, next_q;
    logic             unused_mem;
    assign unused_mem = ^{mem_q[0], mem_q[1], rd_q};
    always_ff @(posedge clk_i) begin
      if (cnt_q == 2'd2 ? pop_i : push_i && (cnt_q == 2'd0 || pop_i))
        head_q <= cnt_q == 2'd2 ? next_q : data_i;
      if (push_i && (cnt_q == 2'd2 || (cnt_q == 2'd1 && !pop_i))) next_q <= data_i;
    end
    assign data_o = head_q;
  end else begin : g_regs
    assign data_o = mem_q[rd_q];
  end

  // The caller's side of the contract.
  `GV_ASSERT(NoPushWhenFull, clr_i || !(push_i && full_o && !pop_i))
  `GV_ASSERT(NoPopWhenEmpty, clr_i || !(pop_i && empty_o))
  // The queue's own invariants.
  `GV_ASSERT(CountInRange, cnt_q <= (PtrWidth+1)'(Depth))
  `GV_ASSERT(PointersAgree, wr_q - rd_q == cnt_q[PtrWidth-1:0])

endmodule
