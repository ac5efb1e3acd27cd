// The board's memory: 2^AddrBits bytes as one port of BeatBits-bit words with byte strobes, and
// the arbiter that shares it between the SPI target (the MCU) and the decoder core. On the iCE40
// UP5K, Yosys (`synth_ice40 -spram`) maps the array below onto the four SB_SPRAM256KA (64 K x 16:
// one at a time, chosen by the top address bits; 16 K x 64: side by side), the byte strobes onto
// their nibble write masks: one access per clock. The granted access is registered before it
// reaches the SPRAM (the requesters' address arithmetic then ends at a flip-flop, not at the
// SPRAM's pins), so a read's data comes two clocks after it is taken; the core's and the SPI
// target's read ports both take responses in order, never stalled, and a read taken after a
// write still sees it.
//
// One access per clock, granted in this order: the SPI target's write, its read, the core's
// write, the core's read. The SPI target moves at most a word every 8 SCK edges, so it never
// waits more than a clock; the core takes every clock the MCU leaves.
`include "gv_assert.svh"

module spram_ctrl #(
  parameter int unsigned AddrBits = 17,  // 17: the UP5K's 128 KiB
  parameter int unsigned BeatBits = 16   // the word: 16 (the SPRAM's own width) or 64
) (
  input  logic                clk_i,
  input  logic                rst_ni,
  // Requester 0: the SPI target.
  input  logic                s_rd_valid_i,
  output logic                s_rd_ready_o,
  input  logic [AddrBits-1:0] s_rd_addr_i,
  output logic                s_rsp_valid_o,
  input  logic                s_wr_valid_i,
  output logic                s_wr_ready_o,
  input  logic [AddrBits-1:0] s_wr_addr_i,
  input  logic [BeatBits-1:0] s_wr_data_i,
  input  logic [BeatBits/8-1:0] s_wr_strb_i,
  // Requester 1: the core.
  input  logic                c_rd_valid_i,
  output logic                c_rd_ready_o,
  input  logic [AddrBits-1:0] c_rd_addr_i,
  output logic                c_rsp_valid_o,
  input  logic                c_wr_valid_i,
  output logic                c_wr_ready_o,
  input  logic [AddrBits-1:0] c_wr_addr_i,
  input  logic [BeatBits-1:0] c_wr_data_i,
  input  logic [BeatBits/8-1:0] c_wr_strb_i,
  // The read data of both (valid with s_rsp_valid_o or c_rsp_valid_o).
  output logic [BeatBits-1:0] rsp_data_o
);

  localparam int unsigned Bytes = BeatBits / 8;
  localparam int unsigned ByteBits = $clog2(Bytes);
  localparam int unsigned WordBits = AddrBits - ByteBits;

  // The grant: one of the four, in priority order.
  assign s_wr_ready_o = 1'b1;
  assign s_rd_ready_o = !s_wr_valid_i;
  assign c_wr_ready_o = !s_wr_valid_i && !s_rd_valid_i;
  assign c_rd_ready_o = !s_wr_valid_i && !s_rd_valid_i && !c_wr_valid_i;

  logic                s_rd, c_rd, wr, en;
  logic [WordBits-1:0] word;
  logic [BeatBits-1:0] wdata;
  logic [Bytes-1:0]    strb;
  assign s_rd  = s_rd_valid_i && s_rd_ready_o;
  assign c_rd  = c_rd_valid_i && c_rd_ready_o;
  assign wr    = s_wr_valid_i || (c_wr_valid_i && c_wr_ready_o);
  assign en    = wr || s_rd || c_rd;
  assign word  = s_wr_valid_i ? s_wr_addr_i[AddrBits-1:ByteBits]
               : (s_rd_valid_i ? s_rd_addr_i[AddrBits-1:ByteBits]
               : (c_wr_valid_i ? c_wr_addr_i[AddrBits-1:ByteBits] : c_rd_addr_i[AddrBits-1:ByteBits]));
  assign wdata = s_wr_valid_i ? s_wr_data_i : c_wr_data_i;
  assign strb  = s_wr_valid_i ? s_wr_strb_i : c_wr_strb_i;

  // The granted access, registered.
  logic                en_q, wr_q, s_rd_q, c_rd_q;
  logic [WordBits-1:0] word_q;
  logic [BeatBits-1:0] wdata_q;
  logic [Bytes-1:0]    strb_q;
  always_ff @(posedge clk_i) begin
    word_q  <= word;
    wdata_q <= wdata;
    strb_q  <= strb;
  end

  // The array (no reset: SPRAM), written with byte strobes; the read port holds its data while
  // a write goes on (the SPRAM's behaviour).
  logic [BeatBits-1:0] mem [1 << WordBits];
  always_ff @(posedge clk_i) begin
    if (en_q) begin
      if (wr_q) begin
        for (int b = 0; b < Bytes; b++) if (strb_q[b]) mem[word_q][8*b +: 8] <= wdata_q[8*b +: 8];
      end else begin
        rsp_data_o <= mem[word_q];
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      en_q          <= 1'b0;
      wr_q          <= 1'b0;
      s_rd_q        <= 1'b0;
      c_rd_q        <= 1'b0;
      s_rsp_valid_o <= 1'b0;
      c_rsp_valid_o <= 1'b0;
    end else begin
      en_q          <= en;
      wr_q          <= wr;
      s_rd_q        <= s_rd;
      c_rd_q        <= c_rd;
      s_rsp_valid_o <= s_rd_q;
      c_rsp_valid_o <= c_rd_q;
    end
  end

  logic unused_addr;  // byte offsets within a word (the requesters send words)
  assign unused_addr = ^{s_rd_addr_i[ByteBits-1:0], s_wr_addr_i[ByteBits-1:0], c_rd_addr_i[ByteBits-1:0],
                         c_wr_addr_i[ByteBits-1:0]};

  // One access per clock; aligned requests.
  `GV_ASSERT(OneAccess, 32'(s_rd) + 32'(c_rd) + 32'(wr) <= 1)
  `GV_ASSERT(Aligned, !(s_rd_valid_i && s_rd_addr_i[ByteBits-1:0] != '0) && !(c_rd_valid_i && c_rd_addr_i[ByteBits-1:0] != '0) &&
                      !(s_wr_valid_i && s_wr_addr_i[ByteBits-1:0] != '0) && !(c_wr_valid_i && c_wr_addr_i[ByteBits-1:0] != '0))

endmodule
