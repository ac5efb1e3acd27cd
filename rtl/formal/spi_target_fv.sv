// Formal harness of `spi_target` (yosys-smtbmc, tests/CMakeLists.txt): any pin activity of the
// master (SCK, CS and data lines changing on any clock, faster than the SPI contract allows), any
// register value, a memory that takes requests when it likes and answers each read once, later;
// the target's memory-port assertions must hold (requests and writes held until taken, one read
// in flight, no response unasked for).
`include "kernel_fv.svh"

module spi_target_fv (
  input logic        clk_i,
  input logic        rst_ni,
  input logic        sck_i,
  input logic        csn_i,
  input logic [3:0]  sdi_i,
  input logic [31:0] reg_rdata_i,
  input logic        rd_req_ready_i,
  input logic        rd_rsp_valid_i,
  input logic [63:0] rd_rsp_data_i,
  input logic        wr_ready_i
);
  logic [3:0]  sdo_o;
  logic        sdo_oe_o, reg_we_o, rd_req_valid_o, wr_valid_o;
  logic [7:0]  reg_addr_o, wr_strb_o;
  logic [31:0] reg_wdata_o;
  logic [9:0]  rd_req_addr_o, wr_addr_o;
  logic [63:0] wr_data_o;
  spi_target #(.Lanes(4), .AddrBits(10)) dut (.*);

  `FV_RESET
  `FV_COVER_STALL(rd_req_valid_o, rd_req_ready_i)
  // The memory answers each read it took once, at least a clock later.
  logic [1:0] out_q = '0;
  always @(posedge clk_i) begin
    if (!rst_ni) out_q <= '0;
    else out_q <= out_q + 2'(rd_req_valid_o && rd_req_ready_i) - 2'(rd_rsp_valid_i);
    assume (!rd_rsp_valid_i || out_q != '0);
  end
endmodule
