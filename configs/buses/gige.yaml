# Gigabit Ethernet with TCP/IP: ~117 MB/s of payload after Ethernet, IP and
# TCP headers at a 1500-byte MTU; tens of microseconds per message.
name: gige
latency-us: 50
bandwidth-mb-s: 117
source: 1 Gb/s line rate; 1460/1538 payload efficiency at MTU 1500
