/* The contract checks of contract.c; returns the number of failures. */
#ifndef ZEROG_FFI_CONTRACT_H
#define ZEROG_FFI_CONTRACT_H
int check_contract(void);
#endif
