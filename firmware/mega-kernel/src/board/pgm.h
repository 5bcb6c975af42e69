// Board seam: constant strings kept in flash on the AVR (8 KB of RAM is too little to copy them).
#pragma once

#if defined(__AVR__)
#include <avr/pgmspace.h>
#define RA_PSTR(s) (__extension__({ static const char __c[] PROGMEM = (s); &__c[0]; }))
#define RA_PROGMEM PROGMEM
#define ra_pgm_byte(p) pgm_read_byte(p)
#define ra_pgm_word(p) pgm_read_word(p)
#define ra_pgm_ptr(p) ((const char*)pgm_read_word(p))
#define ra_memcpy_pgm(dst, src, n) memcpy_P((dst), (src), (n))
#else
#define RA_PSTR(s) (s)
#define RA_PROGMEM
#define ra_pgm_byte(p) (*(const uint8_t*)(p))
#define ra_pgm_word(p) (*(const uint16_t*)(p))
#define ra_pgm_ptr(p) (*(const char* const*)(p))
#include <string.h>
#define ra_memcpy_pgm(dst, src, n) memcpy((dst), (src), (n))
#endif
