//! `beltsim-rapier config --keys`: the config keys with their meanings, units and defaults, as
//! the Markdown table the guide holds (docs/guide/configuration.md); `config` alone prints the
//! embedded default.

#[derive(clap::Args, Debug)]
pub struct ConfigArgs {
    /// Print the key table (Markdown: key, meaning, unit, default) instead of the default config.
    #[arg(long)]
    pub keys: bool,
}

pub fn execute(args: ConfigArgs) -> anyhow::Result<()> {
    if args.keys {
        print!("{}", crate::scenario::keys::markdown());
    } else {
        print!("{}", crate::scenario::PAPER_JSON);
    }
    Ok(())
}
