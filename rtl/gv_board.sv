// The board top level of a UP5K board with an MCU beside the FPGA (pico-ice, iCEBreaker-class):
// the SPI target through which the MCU's firmware reaches the core's registers and the memory
// (docs/spi.md), the memory and its arbiter (spram_ctrl.sv, the four SPRAMs), the decoder core in
// its low-area configuration, and the interrupt pin (STATUS.DONE). One clock domain; the reset
// pin is synchronized (asserted at once, released on a clock edge).
`include "gv_assert.svh"

module gv_board #(
  parameter int unsigned Lanes = 4,       // SPI data lines (1 or 4)
  parameter int unsigned AddrBits = 17,   // the memory: 2^17 bytes, the UP5K's SPRAM
  parameter int unsigned MaxGrid = 65,
  parameter int unsigned PatchBits = 4,
  parameter int unsigned RspDepth = 2,
  parameter int unsigned BeatBits = 16    // the memory port: the SPRAM's 16 bits (or 64: the four side by side)
) (
  input  logic             clk_i,
  input  logic             rst_ni,   // from the MCU (or tied high: the flops start at 0)
  input  logic             sck_i,
  input  logic             csn_i,
  input  logic [Lanes-1:0] sdi_i,
  output logic [Lanes-1:0] sdo_o,
  output logic             sdo_oe_o,
  output logic             irq_o
);

  logic [1:0] rst_q;
  logic       rst_n;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) rst_q <= '0;
    else rst_q <= {rst_q[0], 1'b1};
  end
  assign rst_n = rst_q[1] && rst_ni;  // asserted with the pin, released two clocks after it

  // The SPI target.
  logic                reg_we;
  logic [7:0]          reg_addr;
  logic [31:0]         reg_wdata, reg_rdata;
  logic                s_rd_valid, s_rd_ready, s_rsp_valid, s_wr_valid, s_wr_ready;
  logic [AddrBits-1:0] s_rd_addr, s_wr_addr;
  logic [BeatBits-1:0]   s_wr_data, rsp_data;
  logic [BeatBits/8-1:0] s_wr_strb;
  spi_target #(.Lanes(Lanes), .AddrBits(AddrBits), .BeatBits(BeatBits)) u_spi (
    .clk_i, .rst_ni(rst_n),
    .sck_i, .csn_i, .sdi_i, .sdo_o, .sdo_oe_o,
    .reg_we_o(reg_we), .reg_addr_o(reg_addr), .reg_wdata_o(reg_wdata), .reg_rdata_i(reg_rdata),
    .rd_req_valid_o(s_rd_valid), .rd_req_ready_i(s_rd_ready), .rd_req_addr_o(s_rd_addr),
    .rd_rsp_valid_i(s_rsp_valid), .rd_rsp_data_i(rsp_data),
    .wr_valid_o(s_wr_valid), .wr_ready_i(s_wr_ready), .wr_addr_o(s_wr_addr), .wr_data_o(s_wr_data),
    .wr_strb_o(s_wr_strb)
  );

  // The core.
  logic                c_rd_valid, c_rd_ready, c_rsp_valid, c_wr_valid, c_wr_ready;
  logic [AddrBits-1:0] c_rd_addr, c_wr_addr;
  logic [BeatBits-1:0]   c_wr_data;
  logic [BeatBits/8-1:0] c_wr_strb;
  gv_core #(
    .MaxGrid(MaxGrid), .PatchBits(PatchBits), .RspDepth(RspDepth), .Serial(1'b1), .AddrBits(AddrBits),
    .CfgReadable(1'b0), .BeatBits(BeatBits), .ChanOnly(1'b1)
  ) u_core (
    .clk_i, .rst_ni(rst_n),
    .reg_we_i(reg_we), .reg_addr_i(reg_addr), .reg_wdata_i(reg_wdata), .reg_rdata_o(reg_rdata),
    .irq_o,
    .rd_req_valid_o(c_rd_valid), .rd_req_ready_i(c_rd_ready), .rd_req_addr_o(c_rd_addr),
    .rd_rsp_valid_i(c_rsp_valid), .rd_rsp_data_i(rsp_data),
    .wr_valid_o(c_wr_valid), .wr_ready_i(c_wr_ready), .wr_addr_o(c_wr_addr), .wr_data_o(c_wr_data),
    .wr_strb_o(c_wr_strb)
  );

  // The memory.
  spram_ctrl #(.AddrBits(AddrBits), .BeatBits(BeatBits)) u_mem (
    .clk_i, .rst_ni(rst_n),
    .s_rd_valid_i(s_rd_valid), .s_rd_ready_o(s_rd_ready), .s_rd_addr_i(s_rd_addr), .s_rsp_valid_o(s_rsp_valid),
    .s_wr_valid_i(s_wr_valid), .s_wr_ready_o(s_wr_ready), .s_wr_addr_i(s_wr_addr), .s_wr_data_i(s_wr_data),
    .s_wr_strb_i(s_wr_strb),
    .c_rd_valid_i(c_rd_valid), .c_rd_ready_o(c_rd_ready), .c_rd_addr_i(c_rd_addr), .c_rsp_valid_o(c_rsp_valid),
    .c_wr_valid_i(c_wr_valid), .c_wr_ready_o(c_wr_ready), .c_wr_addr_i(c_wr_addr), .c_wr_data_i(c_wr_data),
    .c_wr_strb_i(c_wr_strb),
    .rsp_data_o(rsp_data)
  );

endmodule
