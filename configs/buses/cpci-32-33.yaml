# CompactPCI, 32 bits at 33 MHz: 132 MB/s peak; bursts with arbitration and
# turnaround give roughly 60 % of that for DMA payloads.
name: cpci-32-33
latency-us: 5
bandwidth-mb-s: 80
source: 32 bit x 33 MHz = 132 MB/s peak (PCI 2.x); ~60 % efficiency assumed for DMA bursts
